# photometric: the dense image term, a device loss term (DESIGN.md §6).
facelab_add_plugin(photometric SOURCES photometric.c LIBS m)
facelab_embed_loss_source(photometric photometric_sample.h)
