/* gaitopt shared-memory gait message, layout version 1.
 *
 * C mirror of gaitopt_shm::GaitMessage (crates/shm/src/layout.rs); see docs/shm.md
 * for the meaning of every field. Little-endian x86_64/aarch64, natural
 * alignment, no packing pragmas needed: every field is naturally aligned and
 * the compiler inserts no padding (checked by the static asserts below and by
 * gaitopt's unit tests).
 *
 * iceoryx2 service settings every consumer must request (open or create):
 *   messaging pattern: publish-subscribe
 *   payload type name: GAITOPT_SHM_TYPE_NAME, size sizeof(gaitopt_gait_message),
 *                      alignment 8; user header "()" (size 0, alignment 1)
 *   history_size, subscriber_max_buffer_size, max_publishers,
 *   max_subscribers, max_nodes: the GAITOPT_SHM_* values below.
 */
#ifndef GAITOPT_SHM_H
#define GAITOPT_SHM_H

#include <stdint.h>
#include <stddef.h>

#define GAITOPT_SHM_DEFAULT_SERVICE_NAME "gaitopt/optimal_gait"
#define GAITOPT_SHM_TYPE_NAME "gaitopt::GaitMessage::v2"
#define GAITOPT_SHM_LAYOUT_VERSION 2
#define GAITOPT_SHM_MAX_SAMPLES 4096
#define GAITOPT_SHM_MAX_PHASES 8
#define GAITOPT_SHM_NAME_CAPACITY 32

#define GAITOPT_SHM_HISTORY_SIZE 1
#define GAITOPT_SHM_SUBSCRIBER_MAX_BUFFER_SIZE 4
#define GAITOPT_SHM_MAX_PUBLISHERS 1
#define GAITOPT_SHM_MAX_SUBSCRIBERS 8
#define GAITOPT_SHM_MAX_NODES 20

/* flags */
#define GAITOPT_SHM_FLAG_KNEE_DATA 0x1u /* knee_* arrays hold data (kneed model); else all 0 */
#define GAITOPT_SHM_FLAG_SYMMETRIC 0x2u /* left-right symmetric gait */

/* gaitopt_gait_phase.kind */
#define GAITOPT_SHM_PHASE_NONE 0u     /* unused slot (index >= phase_count) */
#define GAITOPT_SHM_PHASE_STANCE_1 1u /* s1 */
#define GAITOPT_SHM_PHASE_STANCE_2 2u /* s2 */
#define GAITOPT_SHM_PHASE_DOUBLE 3u   /* d  */
#define GAITOPT_SHM_PHASE_FLIGHT 4u   /* f  */

/* model_code (model_name holds the name in any case) */
#define GAITOPT_SHM_MODEL_OTHER 0u
#define GAITOPT_SHM_MODEL_TELESCOPING 1u
#define GAITOPT_SHM_MODEL_KNEED 2u
#define GAITOPT_SHM_MODEL_SPRINGY_TELESCOPING 3u
#define GAITOPT_SHM_MODEL_SPRINGY_KNEED 4u

/* cost_code (cost_name holds the name in any case) */
#define GAITOPT_SHM_COST_OTHER 0u
#define GAITOPT_SHM_COST_WORK 1u
#define GAITOPT_SHM_COST_GENERALIZED 2u
#define GAITOPT_SHM_COST_MINETTI_ALEXANDER 3u
#define GAITOPT_SHM_COST_FORCE_POWER 4u

/* structure_code (structure_name and the phase table hold it in any case) */
#define GAITOPT_SHM_STRUCTURE_OTHER 0u
#define GAITOPT_SHM_STRUCTURE_RUN 1u       /* "s1 f s2 f" */
#define GAITOPT_SHM_STRUCTURE_WALK 2u      /* "s1 d s2 d" */
#define GAITOPT_SHM_STRUCTURE_SKIP 3u      /* "f s1 d s2" */
#define GAITOPT_SHM_STRUCTURE_S1_D_S1_F 4u /* "s1 d s1 f" */
#define GAITOPT_SHM_STRUCTURE_S2_D_S1_F 5u /* "s2 d s1 f" */
#define GAITOPT_SHM_STRUCTURE_S2_D_S2_F 6u /* "s2 d s2 f" */

/* status_code */
#define GAITOPT_SHM_STATUS_OTHER 0u
#define GAITOPT_SHM_STATUS_CONVERGED 1u
#define GAITOPT_SHM_STATUS_ACCEPTABLE 2u

typedef struct gaitopt_gait_phase {
    uint32_t kind;     /*  0 */
    uint32_t reserved; /*  4, always 0 */
    double start;      /*  8 */
    double duration;   /* 16 */
} gaitopt_gait_phase;  /* 24 bytes */

typedef struct gaitopt_gait_header {
    uint32_t layout_version;                       /*   0 */
    uint32_t flags;                                /*   4 */
    uint64_t sequence;                             /*   8 */
    uint64_t stamp_ns;                             /*  16, ns since UNIX epoch */
    uint32_t model_code;                           /*  24 */
    uint32_t cost_code;                            /*  28 */
    uint32_t structure_code;                       /*  32 */
    uint32_t status_code;                          /*  36 */
    double speed;                                  /*  40, V */
    double stride_length;                          /*  48, D */
    double period;                                 /*  56, T = D/V */
    double cost;                                   /*  64, smoothed cost */
    double positive_work;                          /*  72, W+ */
    double negative_work;                          /*  80, W- */
    double cost_of_transport;                      /*  88, metabolic_cost / D */
    double foot_positions[2];                      /*  96 */
    double peak_leg_force;                         /* 112 */
    double double_support_fraction;                /* 120 */
    double flight_fraction;                        /* 128 */
    double symmetry_error;                         /* 136 */
    uint32_t sample_count;                         /* 144 */
    uint32_t phase_count;                          /* 148 */
    gaitopt_gait_phase phases[GAITOPT_SHM_MAX_PHASES]; /* 152 */
    char structure_name[GAITOPT_SHM_NAME_CAPACITY];    /* 344, NUL-padded ASCII */
    char model_name[GAITOPT_SHM_NAME_CAPACITY];        /* 376 */
    char cost_name[GAITOPT_SHM_NAME_CAPACITY];         /* 408 */
    double metabolic_cost;                         /* 440, exact cost (v2) */
    double objective;                              /* 448, cost + regularization (v2) */
} gaitopt_gait_header; /* 456 bytes */

typedef struct gaitopt_gait_message {
    gaitopt_gait_header header;                    /*      0 */
    double t[GAITOPT_SHM_MAX_SAMPLES];             /*    456 */
    double x[GAITOPT_SHM_MAX_SAMPLES];             /*  33224 */
    double y[GAITOPT_SHM_MAX_SAMPLES];             /*  65992 */
    double vx[GAITOPT_SHM_MAX_SAMPLES];            /*  98760 */
    double vy[GAITOPT_SHM_MAX_SAMPLES];            /* 131528 */
    double leg_force_1[GAITOPT_SHM_MAX_SAMPLES];   /* 164296 */
    double leg_force_2[GAITOPT_SHM_MAX_SAMPLES];   /* 197064 */
    double leg_length_1[GAITOPT_SHM_MAX_SAMPLES];  /* 229832 */
    double leg_length_2[GAITOPT_SHM_MAX_SAMPLES];  /* 262600 */
    double knee_angle_1[GAITOPT_SHM_MAX_SAMPLES];  /* 295368 */
    double knee_angle_2[GAITOPT_SHM_MAX_SAMPLES];  /* 328136 */
    double knee_moment_1[GAITOPT_SHM_MAX_SAMPLES]; /* 360904 */
    double knee_moment_2[GAITOPT_SHM_MAX_SAMPLES]; /* 393672 */
} gaitopt_gait_message; /* 426440 bytes */

_Static_assert(sizeof(gaitopt_gait_phase) == 24, "gaitopt_gait_phase layout");
_Static_assert(sizeof(gaitopt_gait_header) == 456, "gaitopt_gait_header layout");
_Static_assert(offsetof(gaitopt_gait_header, phases) == 152, "gaitopt_gait_header layout");
_Static_assert(offsetof(gaitopt_gait_header, cost_name) == 408, "gaitopt_gait_header layout");
_Static_assert(offsetof(gaitopt_gait_header, metabolic_cost) == 440, "gaitopt_gait_header layout");
_Static_assert(offsetof(gaitopt_gait_header, objective) == 448, "gaitopt_gait_header layout");
_Static_assert(offsetof(gaitopt_gait_message, t) == 456, "gaitopt_gait_message layout");
_Static_assert(offsetof(gaitopt_gait_message, knee_moment_2) == 393672, "gaitopt_gait_message layout");
_Static_assert(sizeof(gaitopt_gait_message) == 426440, "gaitopt_gait_message layout");

/* ------------------------------------------------------------------------
 * The setpoint stream (issue 9): one gaitopt_setpoint_message per control
 * tick on its own service (gaitopt_node: publish_setpoint_shm,
 * setpoint_shm_service). C mirror of gaitopt_shm::SetpointMessage
 * (crates/shm/src/setpoint.rs). SI units of the node's robot, x forward, y left,
 * z up (REP 103; the biped is planar, every y is 0).
 *
 * iceoryx2 service settings every consumer must request: payload type name
 * GAITOPT_SETPOINT_TYPE_NAME, size sizeof(gaitopt_setpoint_message),
 * alignment 8, user header "()"; the GAITOPT_SETPOINT_* values below.
 * ------------------------------------------------------------------------ */
#define GAITOPT_SETPOINT_DEFAULT_SERVICE_NAME "gaitopt/setpoint"
#define GAITOPT_SETPOINT_TYPE_NAME "gaitopt::SetpointMessage::v1"
#define GAITOPT_SETPOINT_LAYOUT_VERSION 1
#define GAITOPT_SETPOINT_HISTORY_SIZE 1
#define GAITOPT_SETPOINT_SUBSCRIBER_MAX_BUFFER_SIZE 32
#define GAITOPT_SETPOINT_MAX_PUBLISHERS 1
#define GAITOPT_SETPOINT_MAX_SUBSCRIBERS 8
#define GAITOPT_SETPOINT_MAX_NODES 20

#define GAITOPT_SETPOINT_FLAG_KNEED 0x1u /* the legs are kneed: knee_* hold data */

/* gaitopt_setpoint_message.gait_class */
#define GAITOPT_GAIT_CLASS_OTHER 0u
#define GAITOPT_GAIT_CLASS_WALK 1u
#define GAITOPT_GAIT_CLASS_RUN 2u
#define GAITOPT_GAIT_CLASS_GROUNDED_RUN 3u
#define GAITOPT_GAIT_CLASS_SKIP 4u
#define GAITOPT_GAIT_CLASS_GALLOP 5u
#define GAITOPT_GAIT_CLASS_HOP 6u
#define GAITOPT_GAIT_CLASS_PENDULAR_RUN 7u

/* gaitopt_setpoint_message.source: what the stride is */
#define GAITOPT_SOURCE_UNSTATED 0u /* a publisher older than the field */
#define GAITOPT_SOURCE_LIBRARY 1u  /* a library gait */
#define GAITOPT_SOURCE_SOLVED 2u   /* solved at this speed between library speeds */
#define GAITOPT_SOURCE_BLEND 3u    /* two library gaits blended while that solve runs */
#define GAITOPT_SOURCE_TRANSITION 4u /* a stride of an optimal transition between two gaits */

typedef struct gaitopt_setpoint_leg {
    double force_n[3];          /*  0: ground force on the body through this leg, N */
    double foot_position_m[3];  /* 24: foot position, m */
    double leg_length_m;        /* 48: leg length on the ground, m (0 off it) */
    double knee_angle_rad;      /* 56: kneed models, else 0 */
    double knee_velocity_radps; /* 64: kneed models, else 0 */
    double knee_moment_nm;      /* 72: kneed models, else 0 */
    uint32_t contact;           /* 80: 1 = foot on the ground */
    uint32_t reserved;          /* 84: 0 */
} gaitopt_setpoint_leg; /* 88 bytes */

typedef struct gaitopt_setpoint_message {
    uint32_t layout_version;          /*   0: GAITOPT_SETPOINT_LAYOUT_VERSION */
    uint32_t flags;                   /*   4: GAITOPT_SETPOINT_FLAG_* */
    uint64_t sequence;                /*   8: 1, 2, 3, ... per publisher */
    uint64_t stamp_ns;                /*  16: ns since the UNIX epoch (= the ROS header stamp) */
    uint64_t monotonic_ns;            /*  24: monotonic ns since the stream started */
    uint64_t stride_index;            /*  32: +1 per stride boundary */
    uint32_t gait_class;              /*  40: GAITOPT_GAIT_CLASS_* */
    uint32_t source;                  /*  44: GAITOPT_SOURCE_* */
    double phase;                     /*  48: [0, 1) */
    double commanded_speed_mps;       /*  56 */
    double actual_speed_mps;          /*  64 */
    double stride_length_m;           /*  72 */
    double stride_period_s;           /*  80 */
    double com_position_m[3];         /*  88 */
    double com_velocity_mps[3];       /* 112 */
    double com_acceleration_mps2[3];  /* 136 */
    gaitopt_setpoint_leg legs[2];     /* 160: legs 1 and 2 */
} gaitopt_setpoint_message; /* 336 bytes */

_Static_assert(sizeof(gaitopt_setpoint_leg) == 88, "gaitopt_setpoint_leg layout");
_Static_assert(offsetof(gaitopt_setpoint_message, phase) == 48, "gaitopt_setpoint_message layout");
_Static_assert(offsetof(gaitopt_setpoint_message, legs) == 160, "gaitopt_setpoint_message layout");
_Static_assert(sizeof(gaitopt_setpoint_message) == 336, "gaitopt_setpoint_message layout");

#endif /* GAITOPT_SHM_H */
