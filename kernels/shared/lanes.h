/* A run of FL_LANES consecutive columns held as one value (kernels only): float8 on a CPU, whose vector unit then
   does the run in one instruction per operation, float on a GPU, whose consecutive work-items take consecutive
   columns. Each lane does float's operations in float's order, so the result does not depend on FL_LANES.
   Built with -D FL_LANES (1, 4 or 8). */
#ifndef FACELAB_SHARED_LANES_H
#define FACELAB_SHARED_LANES_H

#if FL_LANES == 1
typedef float fl_lanes;
#define FL_LANES_LOAD(p) (*(p))
#define FL_LANES_STORE(v, p) (*(p) = (v))
#elif FL_LANES == 4
typedef float4 fl_lanes;
#define FL_LANES_LOAD(p) vload4(0, p)
#define FL_LANES_STORE(v, p) vstore4(v, 0, p)
#elif FL_LANES == 8
typedef float8 fl_lanes;
#define FL_LANES_LOAD(p) vload8(0, p)
#define FL_LANES_STORE(v, p) vstore8(v, 0, p)
#else
#error "FL_LANES must be 1, 4 or 8"
#endif

#endif
