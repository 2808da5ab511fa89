"""The explorer: its controller, the local web server, the notebook widgets and the page."""
