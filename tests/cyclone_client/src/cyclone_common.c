#include "cyclone_common.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int cyc_resolve_domain(int flag) {
  if (flag >= 0) return flag;
  const char *env = getenv("PIVOT_DOMAIN");
  if (env == NULL || *env == '\0') return 0;
  int d;
  if (!cyc_parse_int(env, &d) || d < 0 || d > 232) return -1;
  return d;
}

static dds_qos_t *make_qos(dds_durability_kind_t durability, int32_t depth) {
  dds_qos_t *q = dds_create_qos();
  /* max_blocking_time only matters for a writer whose history is full of unacknowledged
   * samples; one second is plenty for a client that writes a handful of samples. */
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, durability);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

dds_qos_t *cyc_qos_volatile(int32_t depth) { return make_qos(DDS_DURABILITY_VOLATILE, depth); }

dds_qos_t *cyc_qos_latched(int32_t depth) {
  return make_qos(DDS_DURABILITY_TRANSIENT_LOCAL, depth);
}

double cyc_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

bool cyc_wait_writer_matched(dds_entity_t writer, uint32_t count, double timeout_s) {
  const double end = cyc_now_s() + timeout_s;
  for (;;) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK &&
        st.current_count >= count) {
      return true;
    }
    if (cyc_now_s() >= end) return false;
    dds_sleepfor(DDS_MSECS(20));
  }
}

bool cyc_wait_reader_matched(dds_entity_t reader, uint32_t count, double timeout_s) {
  const double end = cyc_now_s() + timeout_s;
  for (;;) {
    dds_subscription_matched_status_t st;
    if (dds_get_subscription_matched_status(reader, &st) == DDS_RETCODE_OK &&
        st.current_count >= count) {
      return true;
    }
    if (cyc_now_s() >= end) return false;
    dds_sleepfor(DDS_MSECS(20));
  }
}

bool cyc_parse_double(const char *text, double *out) {
  if (text == NULL || *text == '\0') return false;
  char *end = NULL;
  errno = 0;
  const double v = strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE) return false;
  *out = v;
  return true;
}

bool cyc_parse_int(const char *text, int *out) {
  if (text == NULL || *text == '\0') return false;
  char *end = NULL;
  errno = 0;
  const long v = strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE || v < -2147483647L || v > 2147483647L) {
    return false;
  }
  *out = (int)v;
  return true;
}

bool cyc_copy_bounded(char *dst, size_t capacity, const char *src) {
  const size_t n = strlen(src);
  if (n + 1 > capacity) {
    dst[0] = '\0';
    return false;
  }
  memcpy(dst, src, n + 1);
  return true;
}

void cyc_report(const char *what, dds_return_t rc) {
  fprintf(stderr, "%s: %s\n", what, dds_strretcode(rc));
}
