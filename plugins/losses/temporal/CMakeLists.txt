# temporal: a host loss term (DESIGN.md §6), built on the header-only plugins/losses/host_term.h.
facelab_add_plugin(temporal SOURCES temporal.cpp LIBS nlohmann_json::nlohmann_json)
