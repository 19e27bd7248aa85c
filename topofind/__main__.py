from topofind.cli import main

raise SystemExit(main())
