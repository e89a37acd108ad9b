# tools/: command-line tools, the experiment, DBC, LCM types.
