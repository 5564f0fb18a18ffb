from breakfast_cli.command_line.entry import main

main()
