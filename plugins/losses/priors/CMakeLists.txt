# priors: a host loss term (DESIGN.md §6), built on the header-only plugins/losses/host_term.h.
facelab_add_plugin(priors SOURCES priors.cpp LIBS nlohmann_json::nlohmann_json)
