from lesample.cli import main

main()
