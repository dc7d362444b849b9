# placeholder: filled by the compute module
