from breakfast_cli.cli import main

main()
