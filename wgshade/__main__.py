from wgshade.cli import run

run()
