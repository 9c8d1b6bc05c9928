/* Names and messages of the status codes. */
#include "subgoal/base.h"

typedef struct {
    sg_status code;
    const char *name;
    const char *message;
} status_entry;

static const status_entry k_statuses[] = {
    {SG_OK, "SG_OK", "success"},
    {SG_E_NULL, "SG_E_NULL", "a required pointer argument is NULL"},
    {SG_E_ARGUMENT, "SG_E_ARGUMENT", "an argument is out of its documented range"},
    {SG_E_WORKSPACE, "SG_E_WORKSPACE", "workspace too small (ask the size query)"},
    {SG_E_ALIGNMENT, "SG_E_ALIGNMENT", "workspace not aligned to SG_ALIGN bytes"},
    {SG_E_CAPACITY, "SG_E_CAPACITY", "more items than the object was sized for"},
    {SG_E_NONFINITE_INPUT, "SG_E_NONFINITE_INPUT", "an input value is NaN or infinite"},
    {SG_E_MODEL_MAGIC, "SG_E_MODEL_MAGIC", "model table: bad magic (not an SGMT table)"},
    {SG_E_MODEL_VERSION, "SG_E_MODEL_VERSION", "model table: unsupported format version"},
    {SG_E_MODEL_TRUNCATED, "SG_E_MODEL_TRUNCATED", "model table: truncated"},
    {SG_E_MODEL_SIZE, "SG_E_MODEL_SIZE", "model table: declared counts do not match its size"},
    {SG_E_MODEL_CRC, "SG_E_MODEL_CRC", "model table: CRC-32 mismatch (corrupted)"},
    {SG_E_MODEL_CHILD, "SG_E_MODEL_CHILD",
     "model table: child index out of range or not after its parent (nodes must be in preorder)"},
    {SG_E_MODEL_FEATURE, "SG_E_MODEL_FEATURE", "model table: feature index out of range"},
    {SG_E_MODEL_NONFINITE, "SG_E_MODEL_NONFINITE", "model table: non-finite number"},
    {SG_E_MODEL_LEAF, "SG_E_MODEL_LEAF", "model table: leaf index out of range"},
    {SG_E_MODEL_CLAMP, "SG_E_MODEL_CLAMP", "model table: clamp range with lo > hi"},
    {SG_E_MODEL_EMPTY, "SG_E_MODEL_EMPTY", "model table: no features, nodes or leaves"},
    {SG_E_MODEL_FLAGS, "SG_E_MODEL_FLAGS", "model table: unknown flags or non-zero reserved field"},
    {SG_E_MODEL_DEPTH, "SG_E_MODEL_DEPTH", "model table: tree deeper than SG_MODEL_MAX_DEPTH"},
    {SG_E_MODEL_RESOLUTION, "SG_E_MODEL_RESOLUTION",
     "model table: resolution negative or not finite"},
    {SG_E_UNKNOWN_ACTION, "SG_E_UNKNOWN_ACTION", "unknown action type"},
    {SG_E_DUPLICATE, "SG_E_DUPLICATE", "defined twice (action type name or parameter id)"},
    {SG_E_NO_MODEL, "SG_E_NO_MODEL", "an action of the chain has no model"},
    {SG_E_FEATURE_COUNT, "SG_E_FEATURE_COUNT",
     "model feature count differs from the action type's feature count"},
    {SG_E_RANGE_INVERTED, "SG_E_RANGE_INVERTED", "free range is inverted (lo > hi)"},
    {SG_E_RANGE_EMPTY, "SG_E_RANGE_EMPTY", "free range is empty (lo == hi; bind the value)"},
    {SG_E_UNDEFINED_ID, "SG_E_UNDEFINED_ID", "parameter id is neither bound nor free"},
    {SG_E_PARAM_COUNT, "SG_E_PARAM_COUNT", "wrong number of parameters for the action type"},
    {SG_E_BAD_TYPE, "SG_E_BAD_TYPE", "inconsistent action type description"},
    {SG_E_FEATURES, "SG_E_FEATURES", "an action's feature map failed"},
    {SG_E_MODEL_NONFINITE_OUT, "SG_E_MODEL_NONFINITE_OUT", "a model returned a non-finite value"},
    {SG_E_FREE_COUNT, "SG_E_FREE_COUNT",
     "decision vector length differs from the chain's free parameter count"},
    {SG_E_MODEL_TYPE, "SG_E_MODEL_TYPE",
     "model table was learned for another action type (its name differs from the type's)"},
    {SG_E_RANGE_DOMAIN, "SG_E_RANGE_DOMAIN",
     "free range (through the parameter's reference) leaves the parameter's domain"},
    {SG_E_BUDGET, "SG_E_BUDGET", "evaluation budget is zero"},
    {SG_E_INFEASIBLE, "SG_E_INFEASIBLE", "no feasible parameter values"},
    {SG_E_NOT_CONVERGED, "SG_E_NOT_CONVERGED", "budget used up before the requested guarantee"},
    {SG_E_STRUCTURE, "SG_E_STRUCTURE",
     "exact refinement needs features affine in the free parameters (direct types; reach with "
     "bound way-point positions)"},
    {SG_E_MSG_DECODE, "SG_E_MSG_DECODE", "message could not be decoded (malformed or truncated)"},
    {SG_E_MSG_VERSION, "SG_E_MSG_VERSION", "unsupported message format version"},
    {SG_E_MSG_INVALID, "SG_E_MSG_INVALID", "message violates its documented limits"},
    {SG_E_MSG_CAPACITY, "SG_E_MSG_CAPACITY", "message: a count exceeds the message's capacity"},
    {SG_E_MSG_NAME, "SG_E_MSG_NAME",
     "message: a name or text field is not NUL-terminated and zero-padded (or is empty)"},
    {SG_E_MSG_ENUM, "SG_E_MSG_ENUM", "message: unknown strategy, status or reason value"},
    {SG_E_MSG_BUFFER, "SG_E_MSG_BUFFER", "buffer too small for the encoded message"},
    {SG_E_MSG_TYPE, "SG_E_MSG_TYPE",
     "message is of another LCM type (fingerprint mismatch: wrong channel or changed layout)"},
    {SG_E_MSG_STALE, "SG_E_MSG_STALE",
     "message time stamp (utime) outside the accepted age window (replayed, delayed or skewed)"},
    {SG_E_EXEC_PHASE, "SG_E_EXEC_PHASE",
     "executive: the call needs another phase (no chain started, or the chain has ended)"},
    {SG_E_EXEC_STEP, "SG_E_EXEC_STEP", "executive: report about a step that is not the current one"},
    {SG_E_EXEC_DURATION, "SG_E_EXEC_DURATION",
     "executive: an executed duration is negative or not finite"},
    {SG_E_EXEC_NONFINITE_SUM, "SG_E_EXEC_NONFINITE_SUM",
     "executive: durations add up to a total that is not finite"},
    {SG_E_EXEC_STATE, "SG_E_EXEC_STATE", "executive: a measured state value is not finite"},
    {SG_E_FILE_OPEN, "SG_E_FILE_OPEN", "file could not be opened (missing or not readable)"},
    {SG_E_FILE_TOO_LARGE, "SG_E_FILE_TOO_LARGE", "file is larger than the buffer given for it"},
    {SG_E_FILE_READ, "SG_E_FILE_READ", "file could not be read (I/O error, or not a regular file)"},
};

static const status_entry *find_status(sg_status status)
{
    size_t i;
    for (i = 0; i < sizeof k_statuses / sizeof k_statuses[0]; ++i)
        if (k_statuses[i].code == status)
            return &k_statuses[i];
    return NULL;
}

const char *sg_strerror(sg_status status)
{
    const status_entry *e = find_status(status);
    return e ? e->message : "unknown status code";
}

const char *sg_status_name(sg_status status)
{
    const status_entry *e = find_status(status);
    return e ? e->name : "SG_E_UNKNOWN";
}
