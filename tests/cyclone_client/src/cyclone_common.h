/* Small helpers shared by the Cyclone DDS programs of tests/cyclone_client: QoS as DESIGN §3
 * and the project's Fast DDS profiles define them, match waiting, argument parsing.
 * Plain C99 on the Cyclone C API; nothing here knows Fast DDS. */
#ifndef PIVOT_CYCLONE_COMMON_H
#define PIVOT_CYCLONE_COMMON_H

#include <stdbool.h>
#include <stdint.h>

#include "dds/dds.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Process exit codes, shared so that scripts can tell the cases apart. */
enum {
  CYC_EXIT_OK = 0,        /* goal SUCCEEDED / every expectation of the probe met */
  CYC_EXIT_FAILED = 1,    /* probe: something arrived but not as expected */
  CYC_EXIT_USAGE = 2,     /* bad arguments or a DDS entity could not be created */
  CYC_EXIT_REJECTED = 3,
  CYC_EXIT_ABORTED = 4,
  CYC_EXIT_CANCELED = 5,
  CYC_EXIT_TIMEOUT = 6,   /* no match, or no terminal state / expected data in time */
  CYC_EXIT_PROTOCOL = 7   /* the GoalState sequence broke DESIGN §3's semantics */
};

/* Domain id: `flag` when >= 0, else env PIVOT_DOMAIN, else 0 (DESIGN §2). Returns -1 if
 * PIVOT_DOMAIN is set but not a number in [0, 232]. */
int cyc_resolve_domain(int flag);

/* Reliable, volatile, KEEP_LAST depth: pivot.event (goals, cancels, plan results) and
 * pivot.stream (status). */
dds_qos_t *cyc_qos_volatile(int32_t depth);
/* Reliable, TRANSIENT_LOCAL, KEEP_LAST depth: pivot.latched (goal_state, plans) and
 * pivot.heartbeat. A transient-local reader only matches a transient-local writer and
 * vice versa where the Fast DDS side requests it, so these must not be mixed up. */
dds_qos_t *cyc_qos_latched(int32_t depth);

/* Monotonic seconds. */
double cyc_now_s(void);

/* Waits until `writer` has at least `count` matched readers (resp. `reader` matched writers)
 * or `timeout_s` passes. Returns true on match. */
bool cyc_wait_writer_matched(dds_entity_t writer, uint32_t count, double timeout_s);
bool cyc_wait_reader_matched(dds_entity_t reader, uint32_t count, double timeout_s);

/* Strict number parsing: the whole string must be a finite-or-not double / an int. */
bool cyc_parse_double(const char *text, double *out);
bool cyc_parse_int(const char *text, int *out);

/* Copies `src` into a bounded IDL string buffer of `capacity` bytes (bound + 1). Returns
 * false, leaving `dst` empty, when `src` does not fit. */
bool cyc_copy_bounded(char *dst, size_t capacity, const char *src);

/* Prints "what: dds error text" to stderr. */
void cyc_report(const char *what, dds_return_t rc);

#ifdef __cplusplus
}
#endif

#endif /* PIVOT_CYCLONE_COMMON_H */
