"""One module per subcommand: its argument parser and a thin ``run`` that calls the library."""
