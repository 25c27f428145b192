import sys

from shearcal.cli import main

sys.exit(main())
