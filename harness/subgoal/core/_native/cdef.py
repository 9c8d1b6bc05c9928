"""cffi declarations of libsubgoal, libsim_ode and the shim, GENERATED from their public
headers by subgoal/_native/generate.py (`make cdef-gen`). Do not edit: change the headers and
regenerate; a test fails when this file is stale."""

CDEF = r'''
#define SGS_FIXED_MAX_FEATURES 8
#define SG_ALIGN 8
#define SG_LINK_RECENT 16
#define SG_MAX_FEATURES 16
#define SG_MAX_PARAMS 16
#define SG_MODEL_FLAG_CLAMP 1
#define SG_MODEL_FORMAT_VERSION 2
#define SG_MODEL_FORMAT_VERSION_MIN 1
#define SG_MODEL_HEADER_BYTES 72
#define SG_MODEL_HEADER_BYTES_V1 64
#define SG_MODEL_MAX_DEPTH 64
#define SG_MODEL_MAX_FEATURES 64
#define SG_MODEL_NAME_BYTES 32
#define SG_MODEL_NODE_BYTES 24
#define SG_MSG_MAX_ACTIONS 16
#define SG_MSG_MAX_BYTES 16384
#define SG_MSG_MAX_IDS 256
#define SG_MSG_MAX_JOINTS 8
#define SG_MSG_MAX_OBJECTS 8
#define SG_MSG_NAME_BYTES 32
#define SG_MSG_TEXT_BYTES 64
#define SG_REFINE_FLAG_BLACK_BOX 1
#define SG_REFINE_FLAG_COLD_START 2
#define SG_REFINE_HORIZON_ALL 4294967295
#define SG_REFINE_MAX_ACTIONS 64
#define SG_REFINE_MAX_FREE 1024
#define SG_STATE_VAR_END 9
#define SG_TYPE_NAME_MAX 31
#define SG_VERSION_MAJOR 0
#define SG_VERSION_MINOR 1
#define SG_VERSION_PATCH 0
#define SIM_FROM_CURRENT 1
#define SIM_FROM_PARAMS 0
#define SIM_MAX_CUPS 4
#define SIM_MAX_TABLES 2
#define SIM_VERSION_MAJOR 0
#define SIM_VERSION_MINOR 1
#define SUBGOAL_ACTION_REQUEST_T_FORMAT_VERSION 2
#define SUBGOAL_ACTION_REQUEST_T_MAX_PARAMS 16
#define SUBGOAL_ACTION_REQUEST_T_NAME_BYTES 32
#define SUBGOAL_ACTION_STATUS_T_FORMAT_VERSION 2
#define SUBGOAL_ACTION_STATUS_T_REASON_ABORTED 8
#define SUBGOAL_ACTION_STATUS_T_REASON_COLLISION 4
#define SUBGOAL_ACTION_STATUS_T_REASON_DROPPED_OBJECT 6
#define SUBGOAL_ACTION_STATUS_T_REASON_INVALID_REQUEST 2
#define SUBGOAL_ACTION_STATUS_T_REASON_LOST_BALL 3
#define SUBGOAL_ACTION_STATUS_T_REASON_NONE 0
#define SUBGOAL_ACTION_STATUS_T_REASON_OTHER 99
#define SUBGOAL_ACTION_STATUS_T_REASON_SIMULATION 7
#define SUBGOAL_ACTION_STATUS_T_REASON_TIMEOUT 1
#define SUBGOAL_ACTION_STATUS_T_REASON_UNREACHABLE 5
#define SUBGOAL_ACTION_STATUS_T_STATUS_ACCEPTED 1
#define SUBGOAL_ACTION_STATUS_T_STATUS_FAILED 4
#define SUBGOAL_ACTION_STATUS_T_STATUS_RUNNING 2
#define SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED 3
#define SUBGOAL_ACTION_STATUS_T_TEXT_BYTES 64
#define SUBGOAL_CHAIN_REQUEST_T_FORMAT_VERSION 1
#define SUBGOAL_CHAIN_REQUEST_T_MAX_ACTIONS 16
#define SUBGOAL_CHAIN_REQUEST_T_MAX_IDS 256
#define SUBGOAL_CHAIN_REQUEST_T_MAX_PARAMS 16
#define SUBGOAL_CHAIN_REQUEST_T_NAME_BYTES 32
#define SUBGOAL_CHAIN_REQUEST_T_STRATEGY_DEFAULT 0
#define SUBGOAL_CHAIN_REQUEST_T_STRATEGY_GREEDY 1
#define SUBGOAL_CHAIN_REQUEST_T_STRATEGY_REFINED 2
#define SUBGOAL_CHAIN_RESULT_T_FORMAT_VERSION 2
#define SUBGOAL_CHAIN_RESULT_T_MAX_PARAMS 16
#define SUBGOAL_CHAIN_RESULT_T_MAX_STEPS 16
#define SUBGOAL_CHAIN_RESULT_T_NAME_BYTES 32
#define SUBGOAL_CHAIN_RESULT_T_STATUS_FAILED 2
#define SUBGOAL_CHAIN_RESULT_T_STATUS_REJECTED 3
#define SUBGOAL_CHAIN_RESULT_T_STATUS_RUNNING 5
#define SUBGOAL_CHAIN_RESULT_T_STATUS_SUCCEEDED 1
#define SUBGOAL_CHAIN_RESULT_T_STATUS_TIMEOUT 4
#define SUBGOAL_CHAIN_RESULT_T_STEP_FAILED 2
#define SUBGOAL_CHAIN_RESULT_T_STEP_NOT_RUN 0
#define SUBGOAL_CHAIN_RESULT_T_STEP_SUCCEEDED 1
#define SUBGOAL_CHAIN_RESULT_T_TEXT_BYTES 64
#define SUBGOAL_ROBOT_STATE_T_FORMAT_VERSION 2
#define SUBGOAL_ROBOT_STATE_T_MAX_JOINTS 8
#define SUBGOAL_ROBOT_STATE_T_MAX_OBJECTS 8
#define SUBGOAL_ROBOT_STATE_T_NAME_BYTES 32
typedef double sg_real;
typedef enum sg_status
{
  SG_OK = 0,
  SG_E_NULL = 1,
  SG_E_ARGUMENT = 2,
  SG_E_WORKSPACE = 3,
  SG_E_ALIGNMENT = 4,
  SG_E_CAPACITY = 5,
  SG_E_NONFINITE_INPUT = 6,
  SG_E_MODEL_MAGIC = 20,
  SG_E_MODEL_VERSION = 21,
  SG_E_MODEL_TRUNCATED = 22,
  SG_E_MODEL_SIZE = 23,
  SG_E_MODEL_CRC = 24,
  SG_E_MODEL_CHILD = 25,
  SG_E_MODEL_FEATURE = 26,
  SG_E_MODEL_NONFINITE = 27,
  SG_E_MODEL_LEAF = 28,
  SG_E_MODEL_CLAMP = 29,
  SG_E_MODEL_EMPTY = 30,
  SG_E_MODEL_FLAGS = 31,
  SG_E_MODEL_DEPTH = 32,
  SG_E_MODEL_RESOLUTION = 33,
  SG_E_UNKNOWN_ACTION = 40,
  SG_E_DUPLICATE = 41,
  SG_E_NO_MODEL = 42,
  SG_E_FEATURE_COUNT = 43,
  SG_E_RANGE_INVERTED = 44,
  SG_E_RANGE_EMPTY = 45,
  SG_E_UNDEFINED_ID = 46,
  SG_E_PARAM_COUNT = 47,
  SG_E_BAD_TYPE = 48,
  SG_E_FEATURES = 49,
  SG_E_MODEL_NONFINITE_OUT = 50,
  SG_E_FREE_COUNT = 51,
  SG_E_MODEL_TYPE = 52,
  SG_E_RANGE_DOMAIN = 53,
  SG_E_BUDGET = 60,
  SG_E_INFEASIBLE = 61,
  SG_E_NOT_CONVERGED = 62,
  SG_E_STRUCTURE = 63,
  SG_E_MSG_DECODE = 80,
  SG_E_MSG_VERSION = 81,
  SG_E_MSG_INVALID = 82,
  SG_E_MSG_CAPACITY = 83,
  SG_E_MSG_NAME = 84,
  SG_E_MSG_ENUM = 85,
  SG_E_MSG_BUFFER = 86,
  SG_E_MSG_TYPE = 87,
  SG_E_MSG_STALE = 88,
  SG_E_EXEC_PHASE = 100,
  SG_E_EXEC_STEP = 101,
  SG_E_EXEC_DURATION = 102,
  SG_E_EXEC_NONFINITE_SUM = 103,
  SG_E_EXEC_STATE = 104,
  SG_E_FILE_OPEN = 120,
  SG_E_FILE_TOO_LARGE = 121,
  SG_E_FILE_READ = 122,
  SG_STATUS_END_
} sg_status;
const char *sg_strerror(sg_status status);
const char *sg_status_name(sg_status status);
typedef struct sg_model
{
  const unsigned char *bytes;
  size_t size;
  uint32_t n_features;
  uint32_t n_nodes;
  uint32_t n_leaves;
  uint32_t flags;
  uint32_t depth;
  sg_real resolution;
  const unsigned char *clamp;
  const unsigned char *nodes;
  const unsigned char *leaves;
  char name[32u + 1];
} sg_model;
sg_status sg_model_view(const void *bytes, size_t size, sg_model *model);
sg_status sg_model_predict(const sg_model *model, const sg_real *features, size_t n_features, sg_real *out);
sg_status sg_model_predict_batch(const sg_model *model, const sg_real *rows, size_t n_rows, size_t stride, sg_real *out, size_t *n_done);
sg_status sg_model_leaf_of(const sg_model *model, const sg_real *features, size_t n_features, uint32_t *leaf);
struct sg_action_type;
sg_status sg_model_check_type(const sg_model *model, const struct sg_action_type *type);
uint32_t sg_crc32(const void *bytes, size_t size);
typedef enum sg_param_role
{
  SG_ROLE_SETTING = 0,
  SG_ROLE_START = 1,
  SG_ROLE_GOAL = 2
} sg_param_role;
typedef enum sg_var
{
  SG_VAR_NONE = 0,
  SG_VAR_X = 1,
  SG_VAR_Y = 2,
  SG_VAR_PHI = 3,
  SG_VAR_V = 4,
  SG_VAR_Q1 = 5,
  SG_VAR_Q2 = 6,
  SG_VAR_DQ1 = 7,
  SG_VAR_DQ2 = 8,
  SG_VAR_VC1 = 9,
  SG_VAR_VC2 = 10,
  SG_VAR_ACC1 = 11,
  SG_VAR_ACC2 = 12,
  SG_VAR_TX = 13,
  SG_VAR_TY = 14,
  SG_VAR_END_
} sg_var;
typedef enum sg_default_rule
{
  SG_DEFAULT_VALUE = 0,
  SG_DEFAULT_MIDPOINT = 1,
  SG_DEFAULT_HOLD = 2
} sg_default_rule;
typedef struct sg_param_info
{
  const char *name;
  const char *unit;
  sg_param_role role;
  sg_var var;
  unsigned char angular;
  sg_default_rule default_rule;
  sg_real default_value;
  sg_real min;
  sg_real max;
} sg_param_info;
typedef struct sg_action_type sg_action_type;
typedef sg_status (*sg_feature_fn)(const sg_action_type *type, const sg_real *params, sg_real *features);
typedef struct sg_affine
{
  int32_t var;
  int32_t negate;
  sg_real scale;
  sg_real offset;
} sg_affine;
typedef int (*sg_structure_fn)(const sg_action_type *type, const sg_affine *params, const sg_real *lo, const sg_real *hi, size_t n_var, sg_affine *features);
struct sg_action_type
{
  const char *name;
  uint32_t n_params;
  const sg_param_info *params;
  uint32_t n_features;
  const char * const *feature_names;
  sg_feature_fn features;
  const void *user;
  sg_structure_fn structure;
};
typedef struct sg_state
{
  uint32_t valid;
  sg_real value[9];
} sg_state;
const char *sg_var_name(sg_var var);
int sg_action_type_find_param(const sg_action_type *type, sg_param_role role, sg_var var);
extern const sg_action_type sg_type_goto_pose;
extern const sg_action_type sg_type_dribble_ball;
extern const sg_action_type sg_type_reach;
extern const sg_action_type sg_type_goto_pose_arm;
extern const sg_action_type sg_type_grip;
extern const sg_action_type sg_type_put;
const sg_action_type * const *sg_builtin_types(size_t *n);
const sg_action_type * const *sg_user_types(size_t *n);
sg_status sg_action_type_check(const sg_action_type *type);
int sg_action_type_param_index(const sg_action_type *type, const char *param_name);
sg_status sg_action_features(const sg_action_type *type, const sg_real *params, size_t n_params, sg_real *features, size_t n_features);
typedef struct sg_registry
{
  const sg_action_type **slots;
  size_t capacity;
  size_t count;
} sg_registry;
sg_status sg_registry_init(sg_registry *registry, const sg_action_type **slots, size_t capacity);
sg_status sg_registry_add_builtins(sg_registry *registry);
sg_status sg_registry_add(sg_registry *registry, const sg_action_type *type);
sg_status sg_registry_find(const sg_registry *registry, const char *name, const sg_action_type **type);
sg_real sg_wrap_angle(sg_real a);
sg_real sg_angle_into_range(sg_real a, sg_real lo, sg_real hi);
int sg_kitchen_arm_ik(sg_real x, sg_real y, sg_real *q1, sg_real *q2);
typedef struct sg_chain sg_chain;
typedef struct sg_param_ref
{
  int32_t id;
  sg_real scale;
  sg_real offset;
} sg_param_ref;
size_t sg_chain_size(size_t max_actions, size_t max_ids);
sg_status sg_chain_init(void *mem, size_t mem_bytes, size_t max_actions, size_t max_ids, sg_chain **chain);
void sg_chain_clear(sg_chain *chain);
sg_status sg_chain_bind(sg_chain *chain, int32_t id, sg_real value);
sg_status sg_chain_set_free(sg_chain *chain, int32_t id, sg_real lo, sg_real hi, int angular);
sg_status sg_chain_add_action(sg_chain *chain, const sg_action_type *type, const sg_model *model, const int32_t *ids, size_t n_ids);
sg_status sg_chain_add_action_refs(sg_chain *chain, const sg_action_type *type, const sg_model *model, const sg_param_ref *refs, size_t n_refs);
sg_status sg_chain_add_action_named(sg_chain *chain, const sg_registry *registry, const char *type_name, const sg_model *model, const int32_t *ids, size_t n_ids);
sg_status sg_chain_set_model(sg_chain *chain, size_t action, const sg_model *model);
size_t sg_chain_n_actions(const sg_chain *chain);
size_t sg_chain_n_ids(const sg_chain *chain);
size_t sg_chain_n_free(const sg_chain *chain);
const sg_action_type *sg_chain_action_type(const sg_chain *chain, size_t action);
sg_status sg_chain_free_info(const sg_chain *chain, size_t k, int32_t *id, sg_real *lo, sg_real *hi, int *angular);
int sg_chain_free_index(const sg_chain *chain, int32_t id);
sg_status sg_chain_id_info(const sg_chain *chain, int32_t id, int *is_free, sg_real *value);
sg_status sg_chain_id_at(const sg_chain *chain, size_t k, int32_t *id, int *is_free, sg_real *value, sg_real *lo, sg_real *hi, int *angular);
int sg_chain_action_uses_free(const sg_chain *chain, size_t action, size_t k);
sg_status sg_chain_validate(const sg_chain *chain);
sg_status sg_chain_validate_detail(const sg_chain *chain, size_t *action, size_t *param);
sg_status sg_chain_default_x(const sg_chain *chain, sg_real *x, size_t n_x);
sg_status sg_chain_action_params(const sg_chain *chain, size_t action, const sg_real *x, size_t n_x, sg_real *params, size_t n_params);
sg_status sg_chain_cost(const sg_chain *chain, const sg_real *x, size_t n_x, sg_real *total, sg_real *per_action, size_t n_per_action);
sg_status sg_chain_cost_range(const sg_chain *chain, size_t first, size_t count, const sg_real *x, size_t n_x, sg_real *total, sg_real *per_action);
const sg_model *sg_chain_action_model(const sg_chain *chain, size_t action);
sg_status sg_chain_action_ref(const sg_chain *chain, size_t action, size_t j, sg_param_ref *ref, int *free_index);
typedef enum sg_refine_mode
{
  SG_REFINE_DEFAULT = 0,
  SG_REFINE_GA = 1,
  SG_REFINE_EXACT = 2
} sg_refine_mode;
typedef enum sg_refine_strategy
{
  SG_STRATEGY_REFINED = 0,
  SG_STRATEGY_GREEDY = 1,
  SG_STRATEGY_DEFAULT = 2
} sg_refine_strategy;
typedef uint64_t (*sg_refine_clock_fn)(void *user);
typedef struct sg_refine_options
{
  sg_refine_mode mode;
  sg_refine_strategy strategy;
  uint32_t budget;
  uint32_t seed;
  uint32_t first_action;
  uint32_t horizon;
  uint32_t max_actions;
  uint32_t population;
  uint32_t stall;
  uint32_t max_depth;
  uint32_t flags;
  sg_real tolerance;
  sg_real accept_fraction;
  const sg_real *x0;
  const sg_real *lower;
  const sg_real *upper;
  sg_refine_clock_fn clock;
  void *clock_user;
  uint64_t deadline;
} sg_refine_options;
typedef struct sg_refine_result
{
  sg_real *x;
  size_t n_x;
  sg_real *per_action;
  size_t n_per_action;
  sg_real total;
  sg_real lower_bound;
  uint32_t evaluations;
  uint32_t nodes;
  uint32_t objectives;
  uint32_t reverted;
  int deadline_hit;
  int certified;
  sg_status status;
} sg_refine_result;
void sg_refine_defaults(sg_refine_options *options);
size_t sg_refine_workspace_size(size_t n_free, const sg_refine_options *options);
sg_status sg_refine(const sg_chain *chain, const sg_refine_options *options, void *workspace, size_t workspace_bytes, sg_refine_result *result);
sg_status sg_refine_commit(sg_chain *chain, size_t action, sg_real *x, size_t n_x, size_t *n_x_out);
sg_status sg_direct_features(const sg_action_type *type, const sg_real *params, sg_real *features);
int sg_direct_structure(const sg_action_type *type, const sg_affine *params, const sg_real *lo, const sg_real *hi, size_t n_var, sg_affine *features);
const sg_action_type *sg_direct_type(uint32_t n_params);
int sg_is_direct_type(const sg_action_type *type);
typedef struct sg_executive sg_executive;
typedef enum sg_exec_phase
{
  SG_EXEC_IDLE = 0,
  SG_EXEC_READY = 1,
  SG_EXEC_DONE = 2
} sg_exec_phase;
typedef enum sg_exec_end
{
  SG_EXEC_NOT_ENDED = 0,
  SG_EXEC_SUCCEEDED = 1,
  SG_EXEC_FAILED = 2,
  SG_EXEC_TIMEOUT = 3,
  SG_EXEC_ABORTED = 4
} sg_exec_end;
typedef enum sg_step_status
{
  SG_STEP_NOT_RUN = 0,
  SG_STEP_SUCCEEDED = 1,
  SG_STEP_FAILED = 2,
  SG_STEP_SENT = 3
} sg_step_status;
typedef struct sg_exec_step
{
  const sg_action_type *type;
  sg_step_status status;
  uint32_t n_params;
  sg_real params[16u];
  sg_real predicted;
  sg_real predicted_rest;
  sg_real executed;
  uint32_t evaluations;
  int certified;
  int deadline_hit;
  sg_status refine_status;
  uint32_t n_bound;
  uint32_t n_clamped;
} sg_exec_step;
typedef struct sg_exec_summary
{
  sg_exec_end end;
  sg_status code;
  int32_t failed_step;
  uint32_t n_steps;
  uint32_t steps_done;
  sg_real predicted_total;
  sg_real executed_total;
  uint32_t n_bound;
  uint32_t n_clamped;
} sg_exec_summary;
typedef struct sg_step_report
{
  uint32_t step;
  int succeeded;
  sg_real duration;
  const sg_state *state;
} sg_step_report;
size_t sg_exec_size(size_t max_actions, size_t max_ids, const sg_refine_options *o);
sg_status sg_exec_init(void *mem, size_t mem_bytes, size_t max_actions, size_t max_ids, const sg_refine_options *o, sg_executive **out);
sg_status sg_exec_start(sg_executive *ex, sg_chain *chain, const sg_refine_options *o);
sg_exec_phase sg_exec_phase_of(const sg_executive *ex);
sg_status sg_exec_current(const sg_executive *ex, sg_exec_step *step, uint32_t *index);
sg_status sg_exec_report(sg_executive *ex, const sg_step_report *report);
sg_status sg_exec_abort(sg_executive *ex, sg_exec_end end, sg_status code);
sg_status sg_exec_get_summary(const sg_executive *ex, sg_exec_summary *summary);
sg_status sg_exec_step_info(const sg_executive *ex, size_t step, sg_exec_step *out);
const sg_chain *sg_exec_chain(const sg_executive *ex);
union float_uint32
{
  float f;
  uint32_t i;
};
union double_uint64
{
  double f;
  uint64_t i;
};
typedef struct ___lcm_hash_ptr __lcm_hash_ptr;
struct ___lcm_hash_ptr
{
  const __lcm_hash_ptr *parent;
  void *v;
};
typedef enum 
{
  LCM_FIELD_INT8_T,
  LCM_FIELD_INT16_T,
  LCM_FIELD_INT32_T,
  LCM_FIELD_INT64_T,
  LCM_FIELD_BYTE,
  LCM_FIELD_FLOAT,
  LCM_FIELD_DOUBLE,
  LCM_FIELD_STRING,
  LCM_FIELD_BOOLEAN,
  LCM_FIELD_USER_TYPE
} lcm_field_type_t;
typedef struct _lcm_field_t lcm_field_t;
struct _lcm_field_t
{
  const char *name;
  lcm_field_type_t type;
  const char *typestr;
  int num_dim;
  int32_t dim_size[50];
  int8_t dim_is_variable[50];
  void *data;
};
typedef int (*lcm_encode_t)(void *buf, int offset, int maxlen, const void *p);
typedef int (*lcm_decode_t)(const void *buf, int offset, int maxlen, void *p);
typedef int (*lcm_decode_cleanup_t)(void *p);
typedef int (*lcm_encoded_size_t)(const void *p);
typedef int (*lcm_struct_size_t)(void);
typedef int (*lcm_num_fields_t)(void);
typedef int (*lcm_get_field_t)(const void *p, int i, lcm_field_t *f);
typedef int64_t (*lcm_get_hash_t)(void);
typedef struct _lcm_type_info_t lcm_type_info_t;
struct _lcm_type_info_t
{
  lcm_encode_t encode;
  lcm_decode_t decode;
  lcm_decode_cleanup_t decode_cleanup;
  lcm_encoded_size_t encoded_size;
  lcm_struct_size_t struct_size;
  lcm_num_fields_t num_fields;
  lcm_get_field_t get_field;
  lcm_get_hash_t get_hash;
};
typedef struct _subgoal_action_request_t subgoal_action_request_t;
struct _subgoal_action_request_t
{
  int64_t utime;
  int16_t format_version;
  int64_t request_id;
  int32_t step;
  int32_t attempt;
  int32_t n_steps;
  uint8_t action_type[32];
  int32_t n_params;
  double params[16];
  double predicted_duration;
};
int subgoal_action_request_t_encode(void *buf, int offset, int maxlen, const subgoal_action_request_t *p);
int subgoal_action_request_t_decode(const void *buf, int offset, int maxlen, subgoal_action_request_t *msg);
int subgoal_action_request_t_decode_cleanup(subgoal_action_request_t *p);
int subgoal_action_request_t_encoded_size(const subgoal_action_request_t *p);
int64_t __subgoal_action_request_t_get_hash(void);
uint64_t __subgoal_action_request_t_hash_recursive(const __lcm_hash_ptr *p);
int __subgoal_action_request_t_encode_array(void *buf, int offset, int maxlen, const subgoal_action_request_t *p, int elements);
int __subgoal_action_request_t_decode_array(const void *buf, int offset, int maxlen, subgoal_action_request_t *p, int elements);
int __subgoal_action_request_t_decode_array_cleanup(subgoal_action_request_t *p, int elements);
int __subgoal_action_request_t_encoded_array_size(const subgoal_action_request_t *p, int elements);
int __subgoal_action_request_t_clone_array(const subgoal_action_request_t *p, subgoal_action_request_t *q, int elements);
typedef struct _subgoal_robot_state_t subgoal_robot_state_t;
struct _subgoal_robot_state_t
{
  int64_t utime;
  int16_t format_version;
  int64_t request_id;
  int32_t step;
  int64_t seq;
  double x;
  double y;
  double phi;
  double v;
  double omega;
  int32_t n_joints;
  double q[8];
  double dq[8];
  int32_t n_objects;
  uint8_t object_name[8][32];
  double object_pos[8][3];
};
int subgoal_robot_state_t_encode(void *buf, int offset, int maxlen, const subgoal_robot_state_t *p);
int subgoal_robot_state_t_decode(const void *buf, int offset, int maxlen, subgoal_robot_state_t *msg);
int subgoal_robot_state_t_decode_cleanup(subgoal_robot_state_t *p);
int subgoal_robot_state_t_encoded_size(const subgoal_robot_state_t *p);
int64_t __subgoal_robot_state_t_get_hash(void);
uint64_t __subgoal_robot_state_t_hash_recursive(const __lcm_hash_ptr *p);
int __subgoal_robot_state_t_encode_array(void *buf, int offset, int maxlen, const subgoal_robot_state_t *p, int elements);
int __subgoal_robot_state_t_decode_array(const void *buf, int offset, int maxlen, subgoal_robot_state_t *p, int elements);
int __subgoal_robot_state_t_decode_array_cleanup(subgoal_robot_state_t *p, int elements);
int __subgoal_robot_state_t_encoded_array_size(const subgoal_robot_state_t *p, int elements);
int __subgoal_robot_state_t_clone_array(const subgoal_robot_state_t *p, subgoal_robot_state_t *q, int elements);
typedef struct _subgoal_action_status_t subgoal_action_status_t;
struct _subgoal_action_status_t
{
  int64_t utime;
  int16_t format_version;
  int64_t request_id;
  int32_t step;
  int32_t attempt;
  int8_t status;
  double duration;
  int32_t reason;
  uint8_t reason_text[64];
  subgoal_robot_state_t state;
};
int subgoal_action_status_t_encode(void *buf, int offset, int maxlen, const subgoal_action_status_t *p);
int subgoal_action_status_t_decode(const void *buf, int offset, int maxlen, subgoal_action_status_t *msg);
int subgoal_action_status_t_decode_cleanup(subgoal_action_status_t *p);
int subgoal_action_status_t_encoded_size(const subgoal_action_status_t *p);
int64_t __subgoal_action_status_t_get_hash(void);
uint64_t __subgoal_action_status_t_hash_recursive(const __lcm_hash_ptr *p);
int __subgoal_action_status_t_encode_array(void *buf, int offset, int maxlen, const subgoal_action_status_t *p, int elements);
int __subgoal_action_status_t_decode_array(const void *buf, int offset, int maxlen, subgoal_action_status_t *p, int elements);
int __subgoal_action_status_t_decode_array_cleanup(subgoal_action_status_t *p, int elements);
int __subgoal_action_status_t_encoded_array_size(const subgoal_action_status_t *p, int elements);
int __subgoal_action_status_t_clone_array(const subgoal_action_status_t *p, subgoal_action_status_t *q, int elements);
typedef struct _subgoal_chain_request_t subgoal_chain_request_t;
struct _subgoal_chain_request_t
{
  int64_t utime;
  int16_t format_version;
  int64_t request_id;
  int8_t strategy;
  int32_t horizon;
  int32_t eval_budget;
  int64_t seed;
  int32_t n_ids;
  int32_t id[256];
  int8_t id_free[256];
  int8_t id_angular[256];
  double id_value[256];
  double id_lo[256];
  double id_hi[256];
  int32_t n_actions;
  uint8_t action_type[16][32];
  uint8_t model_name[16][32];
  int32_t n_params[16];
  int32_t param_id[16][16];
  double param_scale[16][16];
  double param_offset[16][16];
};
int subgoal_chain_request_t_encode(void *buf, int offset, int maxlen, const subgoal_chain_request_t *p);
int subgoal_chain_request_t_decode(const void *buf, int offset, int maxlen, subgoal_chain_request_t *msg);
int subgoal_chain_request_t_decode_cleanup(subgoal_chain_request_t *p);
int subgoal_chain_request_t_encoded_size(const subgoal_chain_request_t *p);
int64_t __subgoal_chain_request_t_get_hash(void);
uint64_t __subgoal_chain_request_t_hash_recursive(const __lcm_hash_ptr *p);
int __subgoal_chain_request_t_encode_array(void *buf, int offset, int maxlen, const subgoal_chain_request_t *p, int elements);
int __subgoal_chain_request_t_decode_array(const void *buf, int offset, int maxlen, subgoal_chain_request_t *p, int elements);
int __subgoal_chain_request_t_decode_array_cleanup(subgoal_chain_request_t *p, int elements);
int __subgoal_chain_request_t_encoded_array_size(const subgoal_chain_request_t *p, int elements);
int __subgoal_chain_request_t_clone_array(const subgoal_chain_request_t *p, subgoal_chain_request_t *q, int elements);
typedef struct _subgoal_chain_result_t subgoal_chain_result_t;
struct _subgoal_chain_result_t
{
  int64_t utime;
  int16_t format_version;
  int64_t request_id;
  int8_t status;
  int32_t error_code;
  int32_t failed_step;
  uint8_t error_text[64];
  int8_t strategy;
  int32_t n_steps;
  uint8_t action_type[16][32];
  int8_t step_status[16];
  double predicted_duration[16];
  double executed_duration[16];
  int32_t n_params[16];
  double params[16][16];
  int32_t evaluations[16];
  double predicted_total;
  double executed_total;
};
int subgoal_chain_result_t_encode(void *buf, int offset, int maxlen, const subgoal_chain_result_t *p);
int subgoal_chain_result_t_decode(const void *buf, int offset, int maxlen, subgoal_chain_result_t *msg);
int subgoal_chain_result_t_decode_cleanup(subgoal_chain_result_t *p);
int subgoal_chain_result_t_encoded_size(const subgoal_chain_result_t *p);
int64_t __subgoal_chain_result_t_get_hash(void);
uint64_t __subgoal_chain_result_t_hash_recursive(const __lcm_hash_ptr *p);
int __subgoal_chain_result_t_encode_array(void *buf, int offset, int maxlen, const subgoal_chain_result_t *p, int elements);
int __subgoal_chain_result_t_decode_array(const void *buf, int offset, int maxlen, subgoal_chain_result_t *p, int elements);
int __subgoal_chain_result_t_decode_array_cleanup(subgoal_chain_result_t *p, int elements);
int __subgoal_chain_result_t_encoded_array_size(const subgoal_chain_result_t *p, int elements);
int __subgoal_chain_result_t_clone_array(const subgoal_chain_result_t *p, subgoal_chain_result_t *q, int elements);
typedef struct sg_msg_error
{
  sg_status status;
  const char *field;
  int32_t index;
  int32_t sub;
} sg_msg_error;
typedef struct sg_model_entry
{
  const char *name;
  const sg_model *model;
} sg_model_entry;
void sg_msg_init_chain_request(subgoal_chain_request_t *msg);
void sg_msg_init_action_request(subgoal_action_request_t *msg);
void sg_msg_init_action_status(subgoal_action_status_t *msg);
void sg_msg_init_robot_state(subgoal_robot_state_t *msg);
void sg_msg_init_chain_result(subgoal_chain_result_t *msg);
sg_status sg_msg_set_name(uint8_t *dst, size_t n, const char *src);
void sg_msg_set_text(uint8_t *dst, size_t n, const char *src);
sg_status sg_msg_get_name(const uint8_t *src, size_t n, char *out, size_t out_size);
sg_status sg_msg_check_chain_request(const subgoal_chain_request_t *msg, const sg_registry *registry, sg_msg_error *err);
sg_status sg_msg_decode_chain_request(const void *buf, size_t len, const sg_registry *registry, subgoal_chain_request_t *msg, sg_msg_error *err);
sg_status sg_msg_build_chain(const subgoal_chain_request_t *msg, const sg_registry *registry, const sg_model_entry *models, size_t n_models, sg_chain *chain, sg_msg_error *err);
sg_status sg_msg_encode_chain_request(const subgoal_chain_request_t *msg, void *buf, size_t cap, size_t *len);
sg_status sg_msg_check_action_request(const subgoal_action_request_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_action_request(const void *buf, size_t len, subgoal_action_request_t *msg, sg_msg_error *err);
sg_status sg_msg_encode_action_request(const subgoal_action_request_t *msg, void *buf, size_t cap, size_t *len);
sg_status sg_msg_check_action_status(const subgoal_action_status_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_action_status(const void *buf, size_t len, subgoal_action_status_t *msg, sg_msg_error *err);
sg_status sg_msg_encode_action_status(const subgoal_action_status_t *msg, void *buf, size_t cap, size_t *len);
sg_status sg_msg_check_robot_state(const subgoal_robot_state_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_robot_state(const void *buf, size_t len, subgoal_robot_state_t *msg, sg_msg_error *err);
sg_status sg_msg_encode_robot_state(const subgoal_robot_state_t *msg, void *buf, size_t cap, size_t *len);
sg_status sg_msg_check_chain_result(const subgoal_chain_result_t *msg, sg_msg_error *err);
sg_status sg_msg_decode_chain_result(const void *buf, size_t len, subgoal_chain_result_t *msg, sg_msg_error *err);
sg_status sg_msg_encode_chain_result(const subgoal_chain_result_t *msg, void *buf, size_t cap, size_t *len);
sg_status sg_msg_peek_request_id(const void *buf, size_t len, int64_t *request_id);
void sg_msg_refine_options(const subgoal_chain_request_t *req, sg_refine_options *o);
void sg_msg_state_of(const subgoal_robot_state_t *msg, sg_state *state);
sg_status sg_msg_exec_action_request(const sg_executive *ex, int64_t request_id, int32_t attempt, int64_t utime, subgoal_action_request_t *msg);
sg_status sg_msg_exec_result(const sg_executive *ex, int64_t request_id, int8_t strategy, int64_t utime, const char *text, subgoal_chain_result_t *res);
void sg_msg_result_reject(int64_t request_id, int64_t utime, sg_status error, const sg_msg_error *err, subgoal_chain_result_t *res);
typedef struct sg_link_config
{
  int64_t retry_us;
  int64_t retry_max_us;
  int64_t query_us;
  int64_t timeout_us;
  int64_t max_age_us;
} sg_link_config;
void sg_link_defaults(sg_link_config *config);
int sg_link_fresh(const sg_link_config *config, int64_t utime, int64_t now_utime);
typedef enum sg_link_verdict
{
  SG_LINK_TAKE = 0,
  SG_LINK_OTHER = 1,
  SG_LINK_DUPLICATE = 2,
  SG_LINK_STALE = 3,
  SG_LINK_UNSENT = 4,
  SG_LINK_OUT_OF_ORDER = 5,
  SG_LINK_MISMATCH = 6,
  SG_LINK_VERDICT_END_
} sg_link_verdict;
const char *sg_link_verdict_name(sg_link_verdict verdict);
typedef struct sg_link_step
{
  int64_t chain_id;
  int32_t step;
  int32_t attempts;
  int acked;
  int finished;
  int64_t next_us;
  int64_t backoff_us;
  int64_t life_us;
  int64_t last_seq;
} sg_link_step;
void sg_link_step_begin(sg_link_step *step, const sg_link_config *config, int64_t chain_id, int32_t index, int64_t now_us);
int sg_link_step_due(const sg_link_step *step, int64_t now_us);
void sg_link_step_sent(sg_link_step *step, const sg_link_config *config, int64_t now_us);
int sg_link_step_expired(const sg_link_step *step, const sg_link_config *config, int64_t now_us);
sg_link_verdict sg_link_step_status(sg_link_step *step, const sg_link_config *config, const subgoal_action_status_t *msg, int64_t now_us, int64_t now_utime);
sg_link_verdict sg_link_step_state(sg_link_step *step, const sg_link_config *config, const subgoal_robot_state_t *msg, int64_t now_us, int64_t now_utime);
typedef struct sg_link_executor
{
  int64_t chain_id;
  int32_t step;
  int32_t attempt;
  int running;
  int have_final;
  subgoal_action_status_t final;
  int64_t recent[16u];
  uint32_t n_recent;
  uint32_t next_recent;
} sg_link_executor;
typedef enum sg_link_request
{
  SG_LINK_REQ_NEW = 0,
  SG_LINK_REQ_RUNNING = 1,
  SG_LINK_REQ_DONE = 2,
  SG_LINK_REQ_BUSY = 3,
  SG_LINK_REQ_OLD = 4,
  SG_LINK_REQ_STALE = 5,
  SG_LINK_REQ_END_
} sg_link_request;
const char *sg_link_request_name(sg_link_request kind);
void sg_link_executor_init(sg_link_executor *ex);
sg_link_request sg_link_executor_classify(sg_link_executor *ex, const sg_link_config *config, const subgoal_action_request_t *msg, int64_t now_utime);
void sg_link_executor_started(sg_link_executor *ex, const subgoal_action_request_t *msg);
void sg_link_executor_finished(sg_link_executor *ex, const subgoal_action_status_t *final);
typedef struct sg_rate_limit
{
  int64_t window_us;
  uint32_t burst;
  int64_t start_us;
  uint32_t used;
  uint32_t suppressed;
  uint64_t total_suppressed;
} sg_rate_limit;
void sg_rate_limit_init(sg_rate_limit *rl, int64_t window_us, uint32_t burst);
int sg_rate_limit_allow(sg_rate_limit *rl, int64_t now_us, uint32_t *suppressed);
typedef enum sim_status
{
  SIM_OK = 0,
  SIM_E_NULL = 1,
  SIM_E_ARGUMENT = 2,
  SIM_E_UNKNOWN_ACTION = 3,
  SIM_E_WRONG_WORLD = 4,
  SIM_E_PARAM_COUNT = 5,
  SIM_E_PARAM_RANGE = 6,
  SIM_E_PRECONDITION = 7,
  SIM_E_STATE = 8,
  SIM_E_NEEDS_RESET = 9,
  SIM_E_BUSY = 10,
  SIM_E_IDLE = 11,
  SIM_E_NOMEM = 12,
  SIM_E_TRAJ = 13,
  SIM_STATUS_END_
} sim_status;
typedef enum sim_failure
{
  SIM_FAIL_NONE = 0,
  SIM_FAIL_TIMEOUT = 1,
  SIM_FAIL_BALL_LOST = 2,
  SIM_FAIL_COLLISION = 3,
  SIM_FAIL_BLOWUP = 4,
  SIM_FAIL_UNREACHABLE = 5,
  SIM_FAIL_GRASP = 6,
  SIM_FAIL_JOINT_LIMIT = 7,
  SIM_FAIL_END_
} sim_failure;
typedef enum sim_world_kind
{
  SIM_WORLD_ARM2 = 0,
  SIM_WORLD_SOCCER = 1,
  SIM_WORLD_KITCHEN = 2,
  SIM_WORLD_END_
} sim_world_kind;
typedef struct sim_options
{
  double dt;
  double time_limit;
  double noise_scale;
  double gain_scale;
  double torque_scale;
  double dribble_v_max;
  double dribble_acc;
  double dribble_lat_acc;
  double dribble_omega_max;
  uint32_t solver_iterations;
  int exact_solver;
} sim_options;
sim_status sim_options_default(sim_world_kind kind, sim_options *options);
typedef struct sim_table
{
  double x;
  double y;
  double sx;
  double sy;
  double h;
} sim_table;
typedef struct sim_cup
{
  double x;
  double y;
  double z;
} sim_cup;
typedef struct sim_state
{
  double t;
  double x;
  double y;
  double phi;
  double v;
  double omega;
  double q[2];
  double dq[2];
  double lift;
  double grip;
  int ball_present;
  double ball[2];
  double ball_v[2];
  uint32_t n_tables;
  sim_table tables[2];
  uint32_t n_cups;
  sim_cup cups[4];
  int held_cup;
} sim_state;
typedef struct sim_sample
{
  double t;
  double x;
  double y;
  double phi;
  double v;
  double omega;
  double q1;
  double q2;
  double dq1;
  double dq2;
  double ball_x;
  double ball_y;
  double ref1;
  double ref2;
} sim_sample;
typedef struct sim_traj
{
  sim_sample *samples;
  size_t capacity;
  size_t count;
  double period;
  int truncated;
} sim_traj;
typedef struct sim_result
{
  int success;
  sim_failure failure;
  double duration;
  uint64_t steps;
  double max_speed;
  double max_joint_speed[2];
  sim_state final_state;
} sim_result;
typedef struct sim_world sim_world;
sim_status sim_world_create(sim_world_kind kind, const sim_options *options, uint64_t seed, sim_world **world);
void sim_world_destroy(sim_world *world);
sim_status sim_world_reset(sim_world *world, uint64_t seed);
sim_status sim_world_seed(sim_world *world, uint64_t seed);
sim_status sim_default_state(sim_world_kind kind, sim_state *state);
sim_status sim_world_set_state(sim_world *world, const sim_state *state);
sim_status sim_world_get_state(const sim_world *world, sim_state *state);
sim_world_kind sim_world_kind_of(const sim_world *world);
const sim_options *sim_world_options(const sim_world *world);
sim_status sim_action_param_count(sim_world_kind kind, const char *action, size_t *n);
sim_status sim_action_begin(sim_world *world, const char *action, const double *params, size_t n_params, unsigned flags, sim_traj *traj);
sim_status sim_action_step(sim_world *world, uint32_t max_steps, int *running);
sim_status sim_world_advance(sim_world *world, uint32_t steps);
sim_status sim_action_abort(sim_world *world);
sim_status sim_action_result(const sim_world *world, sim_result *result);
sim_status sim_execute(sim_world *world, const char *action, const double *params, size_t n_params, unsigned flags, sim_traj *traj, sim_result *result);
double sim_world_dt(const sim_world *world);
const char *sim_last_error(const sim_world *world);
const char *sim_strerror(sim_status status);
const char *sim_failure_name(sim_failure failure);
const char *sim_world_name(sim_world_kind kind);
sim_status sim_world_kind_from_name(const char *name, sim_world_kind *kind);
typedef enum sgs_status
{
  SGS_OK = 0,
  SGS_E_NULL = 1,
  SGS_E_ARGUMENT = 2,
  SGS_E_NONFINITE = 3,
  SGS_E_WEIGHT = 4,
  SGS_E_CAPACITY = 5,
  SGS_E_SOLVE = 6,
  SGS_E_INTERNAL = 7,
  SGS_STATUS_END_
} sgs_status;
const char *sgs_strerror(int status);
const char *sgs_version(void);
int sgs_wls(const double *X, size_t n, size_t p, size_t ldx, const double *y, const double *w, double ridge, double *coef);
int sgs_m5_fit(const double *X, size_t n, size_t p, size_t ldx, const double *y, const double *w, const unsigned char *allowed, double ridge, double *coef, size_t *n_params, double *abs_err_sum, double *est_err);
int sgs_m5_fit_nodes(const double *X, size_t n_rows, size_t p, size_t ldx, const double *y, const size_t *index, const size_t *offset, size_t n_nodes, const unsigned char *allowed, double ridge, double *coef, size_t *n_params, double *abs_err_sum, size_t *failed_node);
typedef struct sgs_accum
{
  size_t p;
  size_t n;
  double wsum;
  double mean_x[8];
  double mean_y;
  double sxx[8 * 8];
  double sxy[8];
  double syy;
} sgs_accum;
int sgs_accum_init(sgs_accum *acc, size_t p);
int sgs_accum_add(sgs_accum *acc, const double *x, double y, double w);
int sgs_accum_solve(const sgs_accum *acc, double ridge, double *coef);
'''

FLOAT_CONSTANTS: dict[str, float] = {
    'SG_KITCHEN_LINK1': 0.5,
    'SG_KITCHEN_LINK2': 0.45,
    'SG_KITCHEN_SHOULDER_X': 0.2,
    'SG_PI': 3.141592653589793,
    'SG_TWO_PI': 6.283185307179586,
    'SG_UNLIMITED': 1e+300,
}
