from lesample_cli.cli import main

main()
