/* Macros that let one header compile as OpenCL C 1.2 (kernels) and as C++ (their twins), so a formula is
   written once (DESIGN.md §3: one definition for both sides). */
#ifndef FACELAB_SHARED_PORTABLE_H
#define FACELAB_SHARED_PORTABLE_H

#ifdef __OPENCL_VERSION__
#define FL_GLOBAL __global
#define FL_CONSTANT __constant
#define FL_FN inline
#else
#define FL_GLOBAL
#define FL_CONSTANT
#define FL_FN inline
#endif

#endif
