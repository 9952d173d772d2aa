# (filled in by the hardening work: control_plane)
