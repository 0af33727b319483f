# Sourced by the tools that need a CAN bus (main.sh, campaign.sh): whether
# this kernel has SocketCAN, asked the way the Python side will use it.
has_socketcan() {
  .venv/bin/python -c 'import socket; socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()' 2>/dev/null
}
