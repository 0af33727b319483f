"""Shared by every part: the error taxonomy (errors), did-you-mean (suggest), YAML files read with
their lines (yaml_file) and hilsim run folders (run_folder)."""
