/* cyclone_mesh_probe: checks wire interop between Eclipse Cyclone DDS and the project's Fast
 * DDS processes in both directions, with types compiled by Cyclone's idlc from idl/health.idl
 * and idl/control.idl and the topic names of the project's topic table only.
 *
 *   cyclone_mesh_probe [--domain N] [--timeout S] [--heartbeat NAME]... [--status COUNT]
 *                      [--plan bad-vertex|table2]... [--plan-start T]
 *
 * Fast DDS -> Cyclone: waits for an ACTIVE heartbeat (pivot/mesh/heartbeat) from every
 * --heartbeat NAME and for COUNT control status samples (pivot/control/status) with strictly
 * increasing steps. Cyclone -> Fast DDS -> Cyclone: writes each --plan on pivot/control/plan
 * and waits for pivot_control's PlanResult for it on pivot/control/plan_result:
 *   bad-vertex  one incline about the unknown vertex "middle_right" (must be refused)
 *   table2      the paper's Table 2 sequence for its box at (0.38, 0, 0) (accepted, with the
 *               geometric prediction), starting at mesh time --plan-start (default 1e6 s:
 *               the robot keeps standing).
 * Prints one line per finding, in a fixed form the tests read, and exits 0 once everything
 * asked for has arrived, 6 on timeout (naming what is missing), 2 on bad arguments. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "control.h"
#include "cyclone_common.h"
#include "health.h"

#define MAX_NAMES 8
#define MAX_PLANS 4
#define MAX_SAMPLES 32

enum PlanKind { PLAN_BAD_VERTEX, PLAN_TABLE2 };

struct Options {
  int domain;
  double timeout_s;
  const char *heartbeat_names[MAX_NAMES];
  int heartbeat_count;
  int status_count;
  enum PlanKind plans[MAX_PLANS];
  int plan_count;
  double plan_start;
};

static void usage(FILE *out) {
  fprintf(out,
          "usage: cyclone_mesh_probe [--domain N] [--timeout S] [--heartbeat NAME]...\n"
          "                          [--status COUNT] [--plan bad-vertex|table2]...\n"
          "                          [--plan-start T]\n");
}

static bool parse_args(int argc, char **argv, struct Options *o) {
  memset(o, 0, sizeof *o);
  o->domain = -1;
  o->timeout_s = 60.0;
  o->plan_start = 1e6;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      usage(stdout);
      exit(CYC_EXIT_OK);
    }
    if (v == NULL) {
      fprintf(stderr, "%s: missing value\n", a);
      return false;
    }
    ++i;
    if (strcmp(a, "--domain") == 0) {
      if (!cyc_parse_int(v, &o->domain) || o->domain < 0 || o->domain > 232) {
        fprintf(stderr, "--domain needs an integer in [0, 232]\n");
        return false;
      }
    } else if (strcmp(a, "--timeout") == 0) {
      if (!cyc_parse_double(v, &o->timeout_s) || !isfinite(o->timeout_s) || o->timeout_s <= 0) {
        fprintf(stderr, "--timeout needs seconds > 0\n");
        return false;
      }
    } else if (strcmp(a, "--heartbeat") == 0) {
      if (o->heartbeat_count == MAX_NAMES || strlen(v) > 64) {
        fprintf(stderr, "--heartbeat: at most %d names of at most 64 characters\n", MAX_NAMES);
        return false;
      }
      o->heartbeat_names[o->heartbeat_count++] = v;
    } else if (strcmp(a, "--status") == 0) {
      if (!cyc_parse_int(v, &o->status_count) || o->status_count < 0) {
        fprintf(stderr, "--status needs a count >= 0\n");
        return false;
      }
    } else if (strcmp(a, "--plan") == 0) {
      if (o->plan_count == MAX_PLANS) {
        fprintf(stderr, "--plan: at most %d plans\n", MAX_PLANS);
        return false;
      }
      if (strcmp(v, "bad-vertex") == 0) {
        o->plans[o->plan_count++] = PLAN_BAD_VERTEX;
      } else if (strcmp(v, "table2") == 0) {
        o->plans[o->plan_count++] = PLAN_TABLE2;
      } else {
        fprintf(stderr, "--plan: unknown plan '%s' (bad-vertex or table2)\n", v);
        return false;
      }
    } else if (strcmp(a, "--plan-start") == 0) {
      if (!cyc_parse_double(v, &o->plan_start) || !isfinite(o->plan_start)) {
        fprintf(stderr, "--plan-start needs a mesh time in seconds\n");
        return false;
      }
    } else {
      fprintf(stderr, "unknown option %s\n", a);
      return false;
    }
  }
  o->domain = cyc_resolve_domain(o->domain);
  if (o->domain < 0) {
    fprintf(stderr, "PIVOT_DOMAIN is not an integer in [0, 232]\n");
    return false;
  }
  return true;
}

static const char *lifecycle_name(pivot_health_LifecycleState s) {
  switch (s) {
    case pivot_health_STATE_UNCONFIGURED: return "UNCONFIGURED";
    case pivot_health_STATE_INACTIVE: return "INACTIVE";
    case pivot_health_STATE_ACTIVE: return "ACTIVE";
    case pivot_health_STATE_FINALIZED: return "FINALIZED";
    case pivot_health_STATE_ERROR: return "ERROR";
  }
  return "UNKNOWN";
}

static const char *phase_name(pivot_control_ControlPhase p) {
  static const char *names[] = {"IDLE", "APPROACH", "GRASP", "MANIPULATE",
                                "STEP", "RELEASE",  "DONE",  "FAULT"};
  return (unsigned)p < sizeof names / sizeof names[0] ? names[p] : "UNKNOWN";
}

/* Fills `plan` (its items buffer is `items`, capacity 8). Box, grasp and sequence of the
 * paper (§5, Table 2): about the near vertices, axes in the resting-box frame. */
static void make_plan(enum PlanKind kind, int index, double start_time,
                      pivot_control_PivotPlan *plan, pivot_control_PlanItem *items) {
  memset(plan, 0, sizeof *plan);
  memset(items, 0, 8 * sizeof *items);
  snprintf(plan->plan_id, sizeof plan->plan_id, "cyclone-%s-%d",
           kind == PLAN_TABLE2 ? "table2" : "bad-vertex", index);
  plan->box_size[0] = 0.2;
  plan->box_size[1] = 0.35;
  plan->box_size[2] = 1.2;
  plan->box_mass = 3.0;
  plan->box_pose[0] = 0.38;
  plan->grasp_height = 0.62;
  plan->grasp_force = 25.0;
  plan->start_time = start_time;
  plan->items._buffer = items;
  plan->items._maximum = 8;
  plan->items._release = false;
  const double deg = M_PI / 180.0;
  if (kind == PLAN_BAD_VERTEX) {
    items[0] = (pivot_control_PlanItem){.type = pivot_control_ITEM_INCLINE,
                                        .axis = {3, -1, 0},
                                        .angle_rad = 5 * deg,
                                        .duration_s = 1.0};
    cyc_copy_bounded(items[0].vertex, sizeof items[0].vertex, "middle_right");
    plan->items._length = 1;
    return;
  }
  static const struct {
    pivot_control_PlanItemType type;
    const char *vertex;
    double axis[3], angle_deg, duration_s, distance_m;
  } table2[] = {
      {pivot_control_ITEM_INCLINE, "near_right", {3, -1, 0}, 5, 1, 0},
      {pivot_control_ITEM_ROTATE, "near_right", {0, 0, 1}, -15, 3, 0},
      {pivot_control_ITEM_INCLINE, "near_right", {3, -1, 0}, -5, 1, 0},
      {pivot_control_ITEM_INCLINE, "near_left", {3, 1, 0}, -5, 1, 0},
      {pivot_control_ITEM_ROTATE, "near_left", {0, 0, 1}, 15, 3, 0},
      {pivot_control_ITEM_INCLINE, "near_left", {3, 1, 0}, 5, 1, 0},
      {pivot_control_ITEM_STEP, "", {0, 0, 0}, 0, 0, 0.05},
  };
  const int n = (int)(sizeof table2 / sizeof table2[0]);
  for (int k = 0; k < n; ++k) {
    items[k].type = table2[k].type;
    cyc_copy_bounded(items[k].vertex, sizeof items[k].vertex, table2[k].vertex);
    memcpy(items[k].axis, table2[k].axis, sizeof items[k].axis);
    items[k].angle_rad = table2[k].angle_deg * deg;
    items[k].duration_s = table2[k].duration_s;
    items[k].distance_m = table2[k].distance_m;
  }
  plan->items._length = (uint32_t)n;
}

int main(int argc, char **argv) {
  struct Options opt;
  if (!parse_args(argc, argv, &opt)) {
    usage(stderr);
    return CYC_EXIT_USAGE;
  }
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)opt.domain, NULL, NULL);
  if (pp < 0) {
    cyc_report("dds_create_participant", pp);
    return CYC_EXIT_USAGE;
  }
  int rc = CYC_EXIT_USAGE;
  const dds_entity_t t_hb =
      dds_create_topic(pp, &pivot_health_Heartbeat_desc, "pivot/mesh/heartbeat", NULL, NULL);
  const dds_entity_t t_status =
      dds_create_topic(pp, &pivot_control_ControlStatus_desc, "pivot/control/status", NULL, NULL);
  const dds_entity_t t_plan =
      dds_create_topic(pp, &pivot_control_PivotPlan_desc, "pivot/control/plan", NULL, NULL);
  const dds_entity_t t_result = dds_create_topic(pp, &pivot_control_PlanResult_desc,
                                                 "pivot/control/plan_result", NULL, NULL);
  if (t_hb < 0 || t_status < 0 || t_plan < 0 || t_result < 0) {
    cyc_report("dds_create_topic", t_hb < 0 ? t_hb : t_status < 0 ? t_status
                                                   : t_plan < 0 ? t_plan : t_result);
    goto done;
  }
  /* QoS as the project's profiles: heartbeats and plans are latched (pivot.heartbeat,
   * pivot.latched: pivot_control's plan reader requests TRANSIENT_LOCAL, so a volatile
   * writer would never match it), status and plan results are volatile. */
  dds_qos_t *latched = cyc_qos_latched(1);
  dds_qos_t *latched_deep = cyc_qos_latched(MAX_SAMPLES);
  dds_qos_t *vol = cyc_qos_volatile(MAX_SAMPLES);
  const dds_entity_t r_hb = dds_create_reader(pp, t_hb, latched_deep, NULL);
  const dds_entity_t r_status = dds_create_reader(pp, t_status, vol, NULL);
  const dds_entity_t r_result = dds_create_reader(pp, t_result, vol, NULL);
  const dds_entity_t w_plan = dds_create_writer(pp, t_plan, latched, NULL);
  dds_delete_qos(latched);
  dds_delete_qos(latched_deep);
  dds_delete_qos(vol);
  if (r_hb < 0 || r_status < 0 || r_result < 0 || w_plan < 0) {
    cyc_report("create reader/writer", r_hb < 0 ? r_hb : r_status < 0 ? r_status
                                                : r_result < 0 ? r_result : w_plan);
    goto done;
  }
  printf("probe: domain %d\n", opt.domain);
  fflush(stdout);

  bool hb_seen[MAX_NAMES] = {false};
  int hb_missing = opt.heartbeat_count;
  int status_seen = 0;
  unsigned long long first_step = 0, last_step = 0;
  bool status_order_ok = true;
  int plan_next = 0;       /* index of the next plan to write */
  bool plan_waiting = false;
  char plan_id[65] = "";
  pivot_control_PivotPlan plan;
  pivot_control_PlanItem items[8];
  void *samples[MAX_SAMPLES];
  dds_sample_info_t infos[MAX_SAMPLES];
  const double t0 = cyc_now_s();
  rc = CYC_EXIT_TIMEOUT;

  for (;;) {
    const bool status_done = status_seen >= opt.status_count;
    if (hb_missing == 0 && status_done && plan_next == opt.plan_count && !plan_waiting) {
      rc = status_order_ok ? CYC_EXIT_OK : CYC_EXIT_FAILED;
      break;
    }
    if (cyc_now_s() - t0 > opt.timeout_s) {
      for (int k = 0; k < opt.heartbeat_count; ++k) {
        if (!hb_seen[k]) fprintf(stderr, "missing: ACTIVE heartbeat of %s\n", opt.heartbeat_names[k]);
      }
      if (!status_done) {
        fprintf(stderr, "missing: %d of %d status samples\n", opt.status_count - status_seen,
                opt.status_count);
      }
      if (plan_waiting) fprintf(stderr, "missing: plan result for %s\n", plan_id);
      if (plan_next < opt.plan_count) {
        fprintf(stderr, "missing: %d plan(s) not sent (no pivot_control plan reader matched)\n",
                opt.plan_count - plan_next);
      }
      break;
    }

    /* One plan at a time, once pivot_control's reader (plan) and writer (result) matched:
     * the result is a volatile event, so this reader must be there before it is written. */
    if (!plan_waiting && plan_next < opt.plan_count) {
      dds_publication_matched_status_t pm;
      dds_subscription_matched_status_t sm;
      if (dds_get_publication_matched_status(w_plan, &pm) == DDS_RETCODE_OK &&
          dds_get_subscription_matched_status(r_result, &sm) == DDS_RETCODE_OK &&
          pm.current_count > 0 && sm.current_count > 0) {
        make_plan(opt.plans[plan_next], plan_next, opt.plan_start, &plan, items);
        const dds_return_t wrc = dds_write(w_plan, &plan);
        if (wrc < 0) {
          cyc_report("dds_write(PivotPlan)", wrc);
          rc = CYC_EXIT_USAGE;
          break;
        }
        memcpy(plan_id, plan.plan_id, sizeof plan_id);
        printf("plan_sent plan_id=%s items=%u\n", plan_id, plan.items._length);
        fflush(stdout);
        plan_waiting = true;
        ++plan_next;
      }
    }

    memset(samples, 0, sizeof samples);
    int n = dds_take(r_hb, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; ++i) {
      const pivot_health_Heartbeat *h = samples[i];
      if (!infos[i].valid_data) continue;
      for (int k = 0; k < opt.heartbeat_count; ++k) {
        if (!hb_seen[k] && h->state == pivot_health_STATE_ACTIVE &&
            strcmp(h->name, opt.heartbeat_names[k]) == 0) {
          hb_seen[k] = true;
          --hb_missing;
          printf("heartbeat name=%s host=%s pid=%d state=%s seq=%llu cycles=%llu counters=%u\n",
                 h->name, h->host, (int)h->pid, lifecycle_name(h->state),
                 (unsigned long long)h->seq, (unsigned long long)h->loop.cycles,
                 h->counters._length);
          fflush(stdout);
        }
      }
    }
    if (n > 0) dds_return_loan(r_hb, samples, n);

    memset(samples, 0, sizeof samples);
    n = dds_take(r_status, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; ++i) {
      const pivot_control_ControlStatus *s = samples[i];
      if (!infos[i].valid_data || status_seen >= opt.status_count) continue;
      if (status_seen == 0) {
        first_step = s->step;
      } else if (s->step <= last_step) {
        status_order_ok = false;
        fprintf(stderr, "status step %llu after %llu\n", (unsigned long long)s->step, last_step);
      }
      last_step = s->step;
      if (++status_seen == opt.status_count) {
        printf("status samples=%d steps=%llu..%llu phase=%s stamp=%.3f plan_id='%s' "
               "com=(%.4f, %.4f, %.4f)\n",
               status_seen, first_step, last_step, phase_name(s->phase), s->stamp, s->plan_id,
               s->com[0], s->com[1], s->com[2]);
        fflush(stdout);
      }
    }
    if (n > 0) dds_return_loan(r_status, samples, n);

    memset(samples, 0, sizeof samples);
    n = dds_take(r_result, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; ++i) {
      const pivot_control_PlanResult *r = samples[i];
      if (!infos[i].valid_data || !plan_waiting || strcmp(r->plan_id, plan_id) != 0) continue;
      printf("plan_result plan_id=%s accepted=%s predicted_final=(%.4f, %.4f, %.4f) step=%llu "
             "reason=\"%s\"\n",
             r->plan_id, r->accepted ? "true" : "false", r->predicted_final[0],
             r->predicted_final[1], r->predicted_final[2], (unsigned long long)r->step,
             r->reason);
      fflush(stdout);
      plan_waiting = false;
    }
    if (n > 0) dds_return_loan(r_result, samples, n);
    dds_sleepfor(DDS_MSECS(10));
  }

done:
  fflush(stdout);
  dds_delete(pp);
  return rc;
}
