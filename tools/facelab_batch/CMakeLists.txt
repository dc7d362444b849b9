# placeholder: filled with the CLI
