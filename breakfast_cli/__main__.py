from breakfast_cli.entry import main

main()
