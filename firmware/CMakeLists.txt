# firmware/: fixed-point core (no float, no double, no heap). Owned by the firmware core.
