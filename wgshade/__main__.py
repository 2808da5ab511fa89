import sys

from wgshade.cli import main

sys.exit(main())
