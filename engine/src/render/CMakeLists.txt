# placeholder: filled by the render module
