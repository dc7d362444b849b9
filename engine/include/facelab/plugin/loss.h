/* Loss-term plugins (DESIGN.md §6, §7; ABI 1.2, key light 1.4): a term of the solve's cost E(θ) = Σ_t λ_t Σ_i ρ_t(r_i(θ)).
 * A term declares its name, the parameter blocks it touches and its config keys, and is one of two kinds:
 *   FACELAB_LOSS_DEVICE: a per-sample function (plugin/loss_sample.h) in OpenCL C 1.2 source that the engine
 *     compiles into its linearisation kernel and chains to the parameters there (dense, per-pixel terms);
 *   FACELAB_LOSS_HOST: residuals with their Jacobian over the problem's columns, computed by the plugin on the
 *     host (sparse, small terms: landmarks, priors, temporal).
 * The engine weighs the residuals (λ, IRLS weights of the term's robust loss) and reduces them; a plugin only
 * computes r and ∂r. docs/plugins.md is the author's guide; plugins/losses/example/ is a complete term. */
#ifndef FACELAB_PLUGIN_LOSS_H
#define FACELAB_PLUGIN_LOSS_H

#include "facelab/plugin/abi.h"
#include "facelab/plugin/loss_sample.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Parameter blocks (DESIGN.md §6), as bits of facelab_loss_term::blocks. */
typedef enum facelab_block_kind {
  FACELAB_BLOCK_POSE = 1u << 0,     /* per frame: axis-angle r (3, radians), then t (3, rig units) */
  FACELAB_BLOCK_WEIGHTS = 1u << 1,  /* per frame: one per rig expression, in [0, 1] (see `weights` below) */
  FACELAB_BLOCK_LIGHT = 1u << 2,    /* per frame or per shot: 27 SH coefficients, light[3k + c] */
  FACELAB_BLOCK_ALBEDO = 1u << 3,   /* per actor: RGB per vertex (gradient only) */
  FACELAB_BLOCK_IDENTITY = 1u << 4, /* per actor: the rig's solver_modes identity weights α */
  FACELAB_BLOCK_SPECULAR = 1u << 5, /* per actor (ABI 1.3): the scale s of the image model's specular lobe (1) */
  FACELAB_BLOCK_KEY = 1u << 6       /* per frame or per shot, as the light (ABI 1.4): the key light's radiance
                                       (3, RGB), then two steps of its direction along fixed tangents (2, 0 at the
                                       values given); the columns follow the light's */
} facelab_block_kind;

typedef enum facelab_loss_kind { FACELAB_LOSS_DEVICE = 1, FACELAB_LOSS_HOST = 2 } facelab_loss_kind;

/* One parameter block of the problem being linearised. Values are always there; `column` is where the block's
 * first parameter sits in the problem's Jacobian columns, or -1 when the block is frozen in this stage. */
typedef struct facelab_block {
  uint32_t kind;       /* one facelab_block_kind bit */
  int32_t frame;       /* plate frame number of a per-frame block; -1 for per-actor and per-shot blocks */
  uint32_t size;
  int32_t column;
  const double* values;
} facelab_block;

/* A point of the rig (a landmark, a pin) as the host evaluates it for one frame: its pixel, the Jacobian of the
 * pixel over the problem's columns, and whether the camera sees it (Embree, DESIGN.md §5). */
typedef struct facelab_landmark_point {
  double model[2];       /* where the rig puts the point, continuous pixels */
  double observed[2];    /* where the detector saw it */
  double confidence;     /* the detector's, in [0, 1]; 0: not observed */
  int32_t visible;       /* 1 when the camera sees the rig's point (a contour slot on the outline counts) */
  int32_t group;         /* the layout's group of the point: 0 face, 1 jaw/oval contour, 2 iris */
} facelab_landmark_point;

/* What a host term sees of the problem during one evaluation; valid during the call only. */
typedef struct facelab_problem {
  uint32_t struct_size;
  uint32_t column_count;            /* columns of the Jacobian rows the term writes */
  uint32_t block_count;
  const facelab_block* blocks;      /* frames in increasing order, then the per-actor/per-shot blocks */
  uint32_t expression_count;
  const char* const* expressions;   /* the rig's expression names, the order of the weights blocks */
  /* The weights block's parameter j is the expression weight w_j except where mouth_close_of[j] >= 0: there it
   * is s ∈ [0, 1] and the expression's weight is s · w[mouth_close_of[j]] (mouthClose = s · jawOpen, so it never
   * exceeds jawOpen). A term on weights works on the parameters; `weight_values` gives the weights themselves. */
  const int32_t* mouth_close_of;
  uint32_t identity_modes;
  double identity_stddev;           /* the rig's prior σ of α */

  /* Host services for this problem. `context` is passed back. Each returns a facelab_status. */
  void* context;
  /* The landmark points of `frame` (capacity >= point count; returns the count), and when `jacobian` is not
   * null, 2 × column_count doubles per point (row-major: ∂u then ∂v). */
  int (*landmarks)(void* context, int32_t frame, facelab_landmark_point* points, double* jacobian,
                   uint32_t capacity);
  /* The expression weights of `frame` (expression_count values), derived from its weights block. */
  int (*weight_values)(void* context, int32_t frame, double* weights);
} facelab_problem;

typedef struct facelab_loss_term {
  uint32_t struct_size;      /* sizeof(facelab_loss_term) as the plugin was built */
  const char* name;          /* "photometric": what the policy's `terms` names; also the symbol prefix */
  const char* version;
  const char* description;
  uint32_t kind;             /* facelab_loss_kind */
  uint32_t blocks;           /* facelab_block_kind bits the term's residuals depend on */
  /* The config keys the term reads (NULL-terminated), each "key: meaning (default)". The engine reads
   * `weight` (λ, default 1) and `robust` ({"kind": "none" | "huber" | "cauchy", "scale": s}) itself. */
  const char* const* config_keys;

  /* `config_json`: the term's object of the policy (may be "{}"). */
  int (*create)(const facelab_host_api* host, const char* config_json, void** instance);
  void (*destroy)(void* instance);

  /* FACELAB_LOSS_DEVICE. `device_source`: OpenCL C 1.2 text that defines <name>_sample (plugin/loss_sample.h
   * is prepended by the engine); its hash joins the program-cache key. `sample`: the same function compiled
   * for the host (the engine's twin and gradient check). `parameters`: up to FACELAB_SAMPLE_MAX_PARAMS floats
   * that the function gets as `params` (returns the count). Host terms leave these null. */
  const char* (*device_source)(void* instance);
  int (*sample)(const facelab_sample* s, const float* params, float* residuals, facelab_sample_derivatives* d);
  int (*parameters)(void* instance, float* params, uint32_t capacity);

  /* FACELAB_LOSS_HOST. `residual_count`: how many residuals evaluate will write for `problem` (>= 0).
   * `evaluate`: the residuals, and when `jacobian` is not null their rows (residual_count × column_count
   * doubles, row-major, zero-filled by the host; columns of frozen blocks do not exist). Device terms leave
   * these null. */
  int (*residual_count)(void* instance, const facelab_problem* problem);
  int (*evaluate)(void* instance, const facelab_problem* problem, double* residuals, double* jacobian);
} facelab_loss_term;

#ifdef __cplusplus
}
#endif

#endif
