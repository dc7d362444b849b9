# Tests of the plugins in plugins/, loaded through the plugin host.
