#!/usr/bin/env bash
# A test campaign (ecu-stub campaign): set up, then every run of the
# campaign file on a local Dask cluster, campaign.csv, junit.xml and
# campaign.png in runs/campaigns/<campaign>/ (or --out). Each run makes a vcan
# of its own, so the workers need root; on a host whose kernel has no
# SocketCAN the whole campaign, its Dask cluster included, goes inside the
# guest harness (tools/vcan_guest.sh), where it is root.
#
#   tools/campaign.sh [CAMPAIGN.yaml] [ecu-stub campaign options: --workers N, --out DIR, --list, ...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
tools/setup.sh
campaign="${1:-configs/campaigns/tip_in_spark_injector.yaml}"
[[ $# -gt 0 ]] && shift
run=(.venv/bin/ecu-stub campaign "$campaign" "$@")

source tools/socketcan.sh
# With --scheduler the runs are the cluster's workers' to make: the guest could not reach them.
if has_socketcan || [[ " $* " == *" --scheduler "* ]]; then
  exec "${run[@]}"
fi
echo "campaign: this kernel has no SocketCAN, so the campaign and its Dask cluster run inside a guest with a real vcan0 (tools/vcan_guest.sh)"
echo "campaign: runs in lock-step as fast as the guest allows; deadlines there are reported, not judged"
exec tools/vcan_guest.sh --timeout "${HILSIM_CAMPAIGN_TIMEOUT_S:-14400}" -- "${run[@]}" --emulated
