"""cffi (ABI mode) declarations of sim_ode/include/sim_ode/sim.h and the loader of libsim_ode.so."""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import cffi

from subgoal.paths import shared_object

CDEF = r"""
typedef enum sim_status {
    SIM_OK = 0, SIM_E_NULL = 1, SIM_E_ARGUMENT = 2, SIM_E_UNKNOWN_ACTION = 3, SIM_E_WRONG_WORLD = 4,
    SIM_E_PARAM_COUNT = 5, SIM_E_PARAM_RANGE = 6, SIM_E_PRECONDITION = 7, SIM_E_STATE = 8,
    SIM_E_NEEDS_RESET = 9, SIM_E_BUSY = 10, SIM_E_IDLE = 11, SIM_E_NOMEM = 12, SIM_E_TRAJ = 13,
    SIM_STATUS_END_
} sim_status;
typedef enum sim_failure {
    SIM_FAIL_NONE = 0, SIM_FAIL_TIMEOUT = 1, SIM_FAIL_BALL_LOST = 2, SIM_FAIL_COLLISION = 3,
    SIM_FAIL_BLOWUP = 4, SIM_FAIL_UNREACHABLE = 5, SIM_FAIL_GRASP = 6, SIM_FAIL_JOINT_LIMIT = 7,
    SIM_FAIL_END_
} sim_failure;
typedef enum sim_world_kind { SIM_WORLD_ARM2 = 0, SIM_WORLD_SOCCER = 1, SIM_WORLD_KITCHEN = 2,
                              SIM_WORLD_END_ } sim_world_kind;
typedef struct sim_options {
    double dt; double time_limit; double noise_scale; double gain_scale; double torque_scale;
    double dribble_v_max; double dribble_acc; double dribble_lat_acc; double dribble_omega_max;
    uint32_t solver_iterations; int exact_solver;
} sim_options;
typedef struct sim_table { double x, y; double sx, sy; double h; } sim_table;
typedef struct sim_cup { double x, y, z; } sim_cup;
typedef struct sim_state {
    double t; double x, y, phi; double v, omega; double q[2], dq[2]; double lift; double grip;
    int ball_present; double ball[2], ball_v[2];
    uint32_t n_tables; sim_table tables[2];
    uint32_t n_cups; sim_cup cups[4];
    int held_cup;
} sim_state;
typedef struct sim_sample {
    double t; double x, y, phi, v, omega; double q1, q2, dq1, dq2; double ball_x, ball_y;
    double ref1, ref2;
} sim_sample;
typedef struct sim_traj { sim_sample *samples; size_t capacity; size_t count; double period;
                          int truncated; } sim_traj;
typedef struct sim_result {
    int success; sim_failure failure; double duration; uint64_t steps; double max_speed;
    double max_joint_speed[2]; sim_state final_state;
} sim_result;
typedef struct sim_world sim_world;
sim_status sim_options_default(sim_world_kind kind, sim_options *options);
sim_status sim_world_create(sim_world_kind kind, const sim_options *options, uint64_t seed,
                            sim_world **world);
void sim_world_destroy(sim_world *world);
sim_status sim_world_reset(sim_world *world, uint64_t seed);
sim_status sim_world_seed(sim_world *world, uint64_t seed);
sim_status sim_default_state(sim_world_kind kind, sim_state *state);
sim_status sim_world_set_state(sim_world *world, const sim_state *state);
sim_status sim_world_get_state(const sim_world *world, sim_state *state);
sim_status sim_action_param_count(sim_world_kind kind, const char *action, size_t *n);
sim_status sim_action_begin(sim_world *world, const char *action, const double *params,
                            size_t n_params, unsigned flags, sim_traj *traj);
sim_status sim_action_step(sim_world *world, uint32_t max_steps, int *running);
sim_status sim_action_abort(sim_world *world);
sim_status sim_world_advance(sim_world *world, uint32_t steps);
sim_status sim_action_result(const sim_world *world, sim_result *result);
sim_status sim_execute(sim_world *world, const char *action, const double *params,
                       size_t n_params, unsigned flags, sim_traj *traj, sim_result *result);
double sim_world_dt(const sim_world *world);
const char *sim_last_error(const sim_world *world);
const char *sim_strerror(sim_status status);
const char *sim_failure_name(sim_failure failure);
const char *sim_world_name(sim_world_kind kind);
sim_status sim_world_kind_from_name(const char *name, sim_world_kind *kind);
"""

ffi = cffi.FFI()
ffi.cdef(CDEF)


@lru_cache(maxsize=None)
def lib() -> Any:
    """The loaded libsim_ode (loaded on first use, so importing never needs a build)."""
    return ffi.dlopen(str(shared_object("libsim_ode")))
