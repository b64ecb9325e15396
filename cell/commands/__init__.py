"""The ``pickcell`` subcommands, one module each; ``cell.cli`` parses the arguments and calls
``<module>.<name>_command(args)``, which returns the exit status."""
