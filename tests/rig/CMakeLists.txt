# placeholder: filled by the rig module
