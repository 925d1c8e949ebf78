from roughnav.cli import main

main()
