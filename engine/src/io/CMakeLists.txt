# placeholder: filled by the io module
