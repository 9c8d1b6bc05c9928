/* subgoal/base.h: the library's scalar type, status codes and error messages.
 * Every function that can fail returns an sg_status; sg_strerror() names each code. */
#ifndef SUBGOAL_BASE_H
#define SUBGOAL_BASE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SG_VERSION_MAJOR 0
#define SG_VERSION_MINOR 1
#define SG_VERSION_PATCH 0

/* The real type of all computations. Double today; a float build is a goal. */
typedef double sg_real;

/* pi and 2 pi, the one definition for the library, its tests and the simulator. */
#define SG_PI 3.14159265358979323846
#define SG_TWO_PI 6.28318530717958647692

/* Status codes. Values are stable: new codes are appended within their group. */
typedef enum sg_status {
    SG_OK = 0,
    /* generic (1..19) */
    SG_E_NULL = 1,            /* a required pointer argument is NULL */
    SG_E_ARGUMENT = 2,        /* an argument is out of its documented range */
    SG_E_WORKSPACE = 3,       /* the caller's workspace is too small */
    SG_E_ALIGNMENT = 4,       /* the caller's workspace is not aligned to SG_ALIGN bytes */
    SG_E_CAPACITY = 5,        /* more items than the object was sized for */
    SG_E_NONFINITE_INPUT = 6, /* an input value is NaN or infinite */
    /* model tables (20..39) */
    SG_E_MODEL_MAGIC = 20,     /* the buffer does not start with "SGMT" */
    SG_E_MODEL_VERSION = 21,   /* format version not supported by this runtime */
    SG_E_MODEL_TRUNCATED = 22, /* buffer shorter than the header or the size it declares */
    SG_E_MODEL_SIZE = 23,      /* declared counts do not add up to the declared size */
    SG_E_MODEL_CRC = 24,       /* CRC-32 of the payload does not match */
    SG_E_MODEL_CHILD = 25,     /* a child index is out of range or not after its parent */
    SG_E_MODEL_FEATURE = 26,   /* a split's feature index is out of range */
    SG_E_MODEL_NONFINITE = 27, /* a threshold, coefficient or clamp bound is not finite */
    SG_E_MODEL_LEAF = 28,      /* a leaf refers to a missing row of coefficients */
    SG_E_MODEL_CLAMP = 29,     /* a clamp range has lo > hi */
    SG_E_MODEL_EMPTY = 30,     /* no nodes, no leaves or no features */
    SG_E_MODEL_FLAGS = 31,     /* unknown flag bits or non-zero reserved fields */
    SG_E_MODEL_DEPTH = 32,     /* tree deeper than SG_MODEL_MAX_DEPTH */
    SG_E_MODEL_RESOLUTION = 33, /* the resolution (version 2) is negative or not finite */
    /* catalogue and chains (40..59) */
    SG_E_UNKNOWN_ACTION = 40,  /* no action type of that name in the registry */
    SG_E_DUPLICATE = 41,       /* an action type or parameter id defined twice */
    SG_E_NO_MODEL = 42,        /* an action of the chain has no model */
    SG_E_FEATURE_COUNT = 43,   /* the model's feature count differs from the action type's */
    SG_E_RANGE_INVERTED = 44,  /* a free range has lo > hi */
    SG_E_RANGE_EMPTY = 45,     /* a free range has lo == hi (bind the value instead) */
    SG_E_UNDEFINED_ID = 46,    /* an action refers to a parameter id that is neither bound nor free */
    SG_E_PARAM_COUNT = 47,     /* wrong number of parameters for the action type */
    SG_E_BAD_TYPE = 48,        /* an action type description is inconsistent */
    SG_E_FEATURES = 49,        /* an action's feature map failed */
    SG_E_MODEL_NONFINITE_OUT = 50, /* a model returned a non-finite prediction */
    SG_E_FREE_COUNT = 51,      /* the decision vector length differs from the free parameter count */
    SG_E_MODEL_TYPE = 52,      /* the model table names another action type than the action's */
    SG_E_RANGE_DOMAIN = 53,    /* a free range (through its reference) leaves a parameter's domain */
    /* refinement (60..79): see subgoal/refine.h */
    SG_E_BUDGET = 60,          /* an evaluation budget of zero */
    SG_E_INFEASIBLE = 61,      /* no feasible parameter values */
    SG_E_NOT_CONVERGED = 62,   /* budget used up before the requested guarantee */
    SG_E_STRUCTURE = 63,       /* exact refinement needs features affine in the free parameters */
    /* messages (80..99): see subgoal/messages.h */
    SG_E_MSG_DECODE = 80,      /* a message could not be decoded */
    SG_E_MSG_VERSION = 81,     /* a message's format version is not supported */
    SG_E_MSG_INVALID = 82,     /* a decoded message violates its documented limits */
    SG_E_MSG_CAPACITY = 83,    /* a count in a message exceeds the message's capacity */
    SG_E_MSG_NAME = 84,        /* a name or text field is not NUL-terminated and zero-padded */
    SG_E_MSG_ENUM = 85,        /* an enumerated field (strategy, status, reason) is unknown */
    SG_E_MSG_BUFFER = 86,      /* the output buffer is too small for the encoded message */
    SG_E_MSG_TYPE = 87,        /* the bytes are another LCM type (fingerprint mismatch) */
    SG_E_MSG_STALE = 88,       /* a message's utime lies outside the accepted age window */
    /* the executive (100..119): see subgoal/executive.h */
    SG_E_EXEC_PHASE = 100,        /* the call needs another phase (no chain, or the chain ended) */
    SG_E_EXEC_STEP = 101,         /* a report about a step that is not the current one */
    SG_E_EXEC_DURATION = 102,     /* an executed duration is negative or not finite */
    SG_E_EXEC_NONFINITE_SUM = 103, /* durations add up to a total that is not finite */
    SG_E_EXEC_STATE = 104,        /* a measured state value is not finite */
    /* the file helper (120..139): see subgoal/model_file.h (libsubgoal_file.a, not the core) */
    SG_E_FILE_OPEN = 120,         /* the file could not be opened (missing or not readable) */
    SG_E_FILE_TOO_LARGE = 121,    /* the file is larger than the caller's buffer */
    SG_E_FILE_READ = 122,         /* reading the file failed (an I/O error, or a directory) */
    SG_STATUS_END_             /* not a code: one past the largest */
} sg_status;

/* The message of a status code: a static string, never NULL (unknown codes say so). */
const char *sg_strerror(sg_status status);

/* The short symbolic name of a code, e.g. "SG_E_MODEL_CRC" (static string, never NULL). */
const char *sg_status_name(sg_status status);

/* Workspaces handed to init functions must be aligned to this many bytes. */
#define SG_ALIGN 8u

/* Round a byte count up to SG_ALIGN (used by the size queries). */
#define SG_ALIGN_UP(n) (((size_t)(n) + (SG_ALIGN - 1u)) & ~(size_t)(SG_ALIGN - 1u))

#ifdef __cplusplus
}
#endif
#endif
