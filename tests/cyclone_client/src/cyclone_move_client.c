/* cyclone_move_client: a "move box to pose" operator client written against Eclipse Cyclone
 * DDS only. It knows idl/operator_api.idl (compiled by Cyclone's idlc) and the topic names and
 * QoS of DESIGN §3, nothing of the Fast DDS side, so a goal it gets through shows the
 * operator API is vendor-neutral.
 *
 *   cyclone_move_client [--domain N] [--cancel-after S] [--timeout S] [--match-timeout S]
 *                       [--settle S] [--strict] [--send-only] [--wait-signal]
 *                       GOAL_ID X Y YAW [POSITION_TOLERANCE [YAW_TOLERANCE]]
 *
 * Writes one MoveBoxGoal on pivot/api/goal once the gateway's reader has matched, prints
 * every GoalState the gateway publishes for that id on pivot/api/goal_state, and exits on
 * the first final state: 0 SUCCEEDED, 3 REJECTED, 4 ABORTED, 5 CANCELED; 6 on a timeout,
 * 7 when the states break DESIGN §3's order (one ACCEPTED|REJECTED, EXECUTING..., one
 * terminal), 2 on bad arguments. --cancel-after S writes a CancelGoal S seconds after
 * ACCEPTED was seen. Before writing, it waits up to --settle S for the gateway's latched
 * history to arrive, the proof that the gateway's goal_state writer has matched this reader
 * (discovery completes on each side at its own time); without that proof a missing first
 * ACCEPTED is reported but tolerated, unless --strict. --send-only writes the goal, waits
 * until every matched goal reader acknowledged it and exits 0 without following states
 * (any goal reader will do, e.g. `pivot echo pivot/api/goal`). --wait-signal is for scripted runs:
 * once matched and settled the client prints "ready" and writes the goal only on SIGUSR1, so
 * that a test can time the goal on the mesh's own clock (a lockstep run then repeats whatever
 * discovery took) while this program still knows nothing but the operator API. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cyclone_common.h"
#include "operator_api.h"

#define MAX_SAMPLES 16

static volatile sig_atomic_t g_interrupted = 0;
static volatile sig_atomic_t g_go = 0;
static void on_signal(int sig) {
  (void)sig;
  g_interrupted = 1;
}
static void on_go(int sig) {
  (void)sig;
  g_go = 1;
}

static const char *status_name(pivot_api_GoalStatus s) {
  switch (s) {
    case pivot_api_GOAL_ACCEPTED: return "ACCEPTED";
    case pivot_api_GOAL_REJECTED: return "REJECTED";
    case pivot_api_GOAL_EXECUTING: return "EXECUTING";
    case pivot_api_GOAL_SUCCEEDED: return "SUCCEEDED";
    case pivot_api_GOAL_ABORTED: return "ABORTED";
    case pivot_api_GOAL_CANCELED: return "CANCELED";
  }
  return "UNKNOWN";
}

static bool is_terminal(pivot_api_GoalStatus s) {
  return s == pivot_api_GOAL_REJECTED || s == pivot_api_GOAL_SUCCEEDED ||
         s == pivot_api_GOAL_ABORTED || s == pivot_api_GOAL_CANCELED;
}

static int exit_code_for(pivot_api_GoalStatus s) {
  switch (s) {
    case pivot_api_GOAL_SUCCEEDED: return CYC_EXIT_OK;
    case pivot_api_GOAL_REJECTED: return CYC_EXIT_REJECTED;
    case pivot_api_GOAL_ABORTED: return CYC_EXIT_ABORTED;
    case pivot_api_GOAL_CANCELED: return CYC_EXIT_CANCELED;
    default: return CYC_EXIT_PROTOCOL;
  }
}

static void usage(FILE *out) {
  fprintf(out,
          "usage: cyclone_move_client [--domain N] [--cancel-after S] [--timeout S]\n"
          "                           [--match-timeout S] [--settle S] [--strict] [--send-only]\n"
          "                           [--wait-signal]\n"
          "                           GOAL_ID X Y YAW [POS_TOL [YAW_TOL]]\n"
          "  Sends a MoveBoxGoal (world frame: metres, radians; tolerance 0 = the gateway's\n"
          "  default) over Cyclone DDS and follows its GoalState until a final state.\n"
          "  --domain N         DDS domain (else PIVOT_DOMAIN, else 0)\n"
          "  --cancel-after S   send CancelGoal S seconds after ACCEPTED\n"
          "  --timeout S        give up waiting for a final state after S seconds (600)\n"
          "  --match-timeout S  give up waiting for the gateway's endpoints after S (30)\n"
          "  --send-only        write the goal, wait for its acknowledgement, exit 0\n"
          "  --settle S         after matching, wait up to S (2) for the gateway's history\n"
          "  --wait-signal      once ready, write the goal only on SIGUSR1\n"
          "  --strict           a missing ACCEPTED is a protocol violation even when the\n"
          "                     gateway's writer may have matched this reader late\n"
          "exit: 0 SUCCEEDED, 3 REJECTED, 4 ABORTED, 5 CANCELED, 6 timeout, 7 protocol\n"
          "      violation, 2 bad arguments or DDS setup failure\n");
}

struct Options {
  int domain;
  double cancel_after_s; /* < 0: never */
  double timeout_s;
  double match_timeout_s;
  bool send_only;
  double settle_s;
  bool wait_signal;
  bool strict;
  const char *goal_id;
  double x, y, yaw, position_tolerance, yaw_tolerance;
};

static bool parse_args(int argc, char **argv, struct Options *o) {
  o->domain = -1;
  o->cancel_after_s = -1.0;
  o->timeout_s = 600.0;
  o->match_timeout_s = 30.0;
  o->position_tolerance = 0.0;
  o->yaw_tolerance = 0.0;
  o->send_only = false;
  o->settle_s = 2.0;
  o->wait_signal = false;
  o->strict = false;
  const char *positional[6];
  int n = 0;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const bool has_value = i + 1 < argc;
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      usage(stdout);
      exit(CYC_EXIT_OK);
    } else if (strcmp(a, "--domain") == 0) {
      if (!has_value || !cyc_parse_int(argv[++i], &o->domain) || o->domain < 0 ||
          o->domain > 232) {
        fprintf(stderr, "--domain needs an integer in [0, 232]\n");
        return false;
      }
    } else if (strcmp(a, "--send-only") == 0) {
      o->send_only = true;
    } else if (strcmp(a, "--wait-signal") == 0) {
      o->wait_signal = true;
    } else if (strcmp(a, "--strict") == 0) {
      o->strict = true;
    } else if (strcmp(a, "--cancel-after") == 0 || strcmp(a, "--timeout") == 0 ||
               strcmp(a, "--match-timeout") == 0 || strcmp(a, "--settle") == 0) {
      double v;
      if (!has_value || !cyc_parse_double(argv[++i], &v) || !isfinite(v) || v < 0.0) {
        fprintf(stderr, "%s needs a number of seconds >= 0\n", a);
        return false;
      }
      if (strcmp(a, "--cancel-after") == 0) o->cancel_after_s = v;
      else if (strcmp(a, "--timeout") == 0) o->timeout_s = v;
      else if (strcmp(a, "--settle") == 0) o->settle_s = v;
      else o->match_timeout_s = v;
    } else if (a[0] == '-' && a[1] == '-') {
      fprintf(stderr, "unknown option %s\n", a);
      return false;
    } else {
      if (n == 6) {
        fprintf(stderr, "too many arguments (from '%s')\n", a);
        return false;
      }
      positional[n++] = a;
    }
  }
  if (n < 4) {
    fprintf(stderr, "need GOAL_ID X Y YAW\n");
    return false;
  }
  o->goal_id = positional[0];
  /* Numbers are passed on as given, NaN and negative tolerances included: refusing a bad
   * goal is the gateway's job, and this client is how a test shows that it does. */
  double *fields[5] = {&o->x, &o->y, &o->yaw, &o->position_tolerance, &o->yaw_tolerance};
  const char *names[5] = {"X", "Y", "YAW", "POSITION_TOLERANCE", "YAW_TOLERANCE"};
  for (int k = 1; k < n; ++k) {
    if (!cyc_parse_double(positional[k], fields[k - 1])) {
      fprintf(stderr, "%s: '%s' is not a number\n", names[k - 1], positional[k]);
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

/* The order DESIGN §3 promises for one goal. */
struct Tracker {
  bool answered;  /* ACCEPTED or REJECTED seen */
  bool accepted;
  double accepted_at;
  bool terminal;
  pivot_api_GoalStatus last;
  unsigned count;
};

/* Returns NULL if `s` may follow what was seen so far, else what is wrong. `lenient`: a first
 * state after ACCEPTED (EXECUTING or terminal) is taken to imply the ACCEPTED this reader did
 * not get — possible only when the gateway's writer matched this reader after replacing it. */
static const char *check_order(const struct Tracker *t, pivot_api_GoalStatus s, bool lenient) {
  if (t->terminal) return "a state after the final state";
  if (!t->answered) {
    if (s != pivot_api_GOAL_ACCEPTED && s != pivot_api_GOAL_REJECTED && !lenient) {
      return "the first state is neither ACCEPTED nor REJECTED";
    }
    return NULL;
  }
  if (s == pivot_api_GOAL_ACCEPTED || s == pivot_api_GOAL_REJECTED) {
    return "a second ACCEPTED/REJECTED";
  }
  return NULL;
}

int main(int argc, char **argv) {
  struct Options opt;
  if (!parse_args(argc, argv, &opt)) {
    usage(stderr);
    return CYC_EXIT_USAGE;
  }
  pivot_api_MoveBoxGoal goal;
  memset(&goal, 0, sizeof goal);
  if (!cyc_copy_bounded(goal.goal_id, sizeof goal.goal_id, opt.goal_id)) {
    fprintf(stderr, "GOAL_ID is longer than the IDL's string<64>\n");
    return CYC_EXIT_USAGE;
  }
  goal.target.x = opt.x;
  goal.target.y = opt.y;
  goal.target.yaw = opt.yaw;
  goal.position_tolerance = opt.position_tolerance;
  goal.yaw_tolerance = opt.yaw_tolerance;

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGUSR1, on_go);

  int rc = CYC_EXIT_USAGE;
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)opt.domain, NULL, NULL);
  if (pp < 0) {
    cyc_report("dds_create_participant", pp);
    return CYC_EXIT_USAGE;
  }
  const dds_entity_t t_goal =
      dds_create_topic(pp, &pivot_api_MoveBoxGoal_desc, "pivot/api/goal", NULL, NULL);
  const dds_entity_t t_cancel =
      dds_create_topic(pp, &pivot_api_CancelGoal_desc, "pivot/api/cancel", NULL, NULL);
  const dds_entity_t t_state =
      dds_create_topic(pp, &pivot_api_GoalState_desc, "pivot/api/goal_state", NULL, NULL);
  if (t_goal < 0 || t_cancel < 0 || t_state < 0) {
    cyc_report("dds_create_topic", t_goal < 0 ? t_goal : t_cancel < 0 ? t_cancel : t_state);
    goto done;
  }
  /* Writers: reliable, volatile (DESIGN §3). Readers: reliable, transient-local so a state
   * written before the match still arrives. Depth 8 rather than 1 on the reader: history
   * depth is not part of QoS matching, and a deeper reader does not lose an ACCEPTED that
   * an EXECUTING follows before this loop takes it. */
  dds_qos_t *wq = cyc_qos_volatile(8);
  dds_qos_t *rq = cyc_qos_latched(8);
  const dds_entity_t w_goal = dds_create_writer(pp, t_goal, wq, NULL);
  const dds_entity_t w_cancel = dds_create_writer(pp, t_cancel, wq, NULL);
  const dds_entity_t r_state = dds_create_reader(pp, t_state, rq, NULL);
  dds_delete_qos(wq);
  dds_delete_qos(rq);
  if (w_goal < 0 || w_cancel < 0 || r_state < 0) {
    cyc_report("create writer/reader", w_goal < 0 ? w_goal : w_cancel < 0 ? w_cancel : r_state);
    goto done;
  }

  printf("domain %d: waiting for the operator gateway (pivot/api/goal, pivot/api/goal_state)\n",
         opt.domain);
  fflush(stdout);
  const double t_match = cyc_now_s();
  /* A volatile reader only gets samples written after it matched: write once it has. */
  if (!cyc_wait_writer_matched(w_goal, 1, opt.match_timeout_s) ||
      (!opt.send_only &&
       !cyc_wait_reader_matched(r_state, 1, opt.match_timeout_s - (cyc_now_s() - t_match))) ||
      (opt.cancel_after_s >= 0.0 &&
       !cyc_wait_writer_matched(w_cancel, 1, opt.match_timeout_s - (cyc_now_s() - t_match)))) {
    fprintf(stderr, "no operator gateway matched within %.0f s on domain %d\n",
            opt.match_timeout_s, opt.domain);
    rc = CYC_EXIT_TIMEOUT;
    goto done;
  }

  const dds_entity_t ws = dds_create_waitset(pp);
  const dds_entity_t cond = dds_create_readcondition(r_state, DDS_ANY_STATE);
  dds_waitset_attach(ws, cond, r_state);

  void *samples[MAX_SAMPLES];
  dds_sample_info_t infos[MAX_SAMPLES];

  /* Discovery is not symmetric: this reader has matched the gateway's goal_state writer, but
   * that writer may not have matched this reader yet. If it matches only after the goal's
   * ACCEPTED was replaced by an EXECUTING (keep-last 1 per goal, DESIGN §3), the ACCEPTED never
   * reaches this client. The gateway's latched history (the last state of every earlier goal)
   * arrives as soon as its writer has matched this reader, so it is the proof to wait for;
   * a gateway without history gives none, and then the client waits --settle seconds.
   * A goal id used before has a latched state already: it is shown, not counted. */
  int history = 0;
  if (opt.send_only) opt.settle_s = 0.0;  /* any goal reader will do; there may be no gateway */
  const double t_settle = cyc_now_s();
  int n = 0;
  while (history == 0 && cyc_now_s() - t_settle < opt.settle_s && !g_interrupted) {
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(50));
    memset(samples, 0, sizeof samples);
    n = dds_take(r_state, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; ++i) {
      const pivot_api_GoalState *s = samples[i];
      if (!infos[i].valid_data) continue;
      ++history;
      if (strcmp(s->goal_id, goal.goal_id) == 0) {
        printf("(earlier state of goal %s: %s)\n", s->goal_id, status_name(s->status));
      }
    }
    if (n > 0) dds_return_loan(r_state, samples, n);
  }
  if (opt.send_only) {
    /* nothing to report */
  } else if (history > 0) {
    printf("gateway history received (%d earlier goal state%s): its writer has matched this "
           "reader\n", history, history == 1 ? "" : "s");
  } else {
    printf("no gateway history within %.1f s (a fresh gateway has none)\n", opt.settle_s);
  }

  if (opt.wait_signal) {
    printf("ready: waiting for SIGUSR1 to write the goal\n");
    fflush(stdout);
    const double t_ready = cyc_now_s();
    while (!g_go && !g_interrupted && cyc_now_s() - t_ready < opt.match_timeout_s) {
      dds_sleepfor(DDS_USECS(200));
    }
    if (!g_go) {
      fprintf(stderr, g_interrupted ? "interrupted\n" : "no SIGUSR1 within --match-timeout\n");
      rc = CYC_EXIT_TIMEOUT;
      goto done;
    }
  }
  dds_return_t wrc = dds_write(w_goal, &goal);
  if (wrc < 0) {
    cyc_report("dds_write(MoveBoxGoal)", wrc);
    goto done;
  }
  const double t0 = cyc_now_s();
  printf("goal %s sent: target (%.6g, %.6g, %.6g) tolerances %.6g m %.6g rad\n", goal.goal_id,
         goal.target.x, goal.target.y, goal.target.yaw, goal.position_tolerance,
         goal.yaw_tolerance);
  fflush(stdout);
  if (opt.send_only) {
    wrc = dds_wait_for_acks(w_goal, DDS_SECS(10));
    if (wrc < 0) {
      cyc_report("dds_wait_for_acks(MoveBoxGoal)", wrc);
      rc = CYC_EXIT_TIMEOUT;
    } else {
      printf("goal %s acknowledged\n", goal.goal_id);
      rc = CYC_EXIT_OK;
    }
    goto done;
  }

  struct Tracker tr;
  memset(&tr, 0, sizeof tr);
  bool cancel_sent = false;
  rc = CYC_EXIT_TIMEOUT;
  while (!tr.terminal) {
    const double now = cyc_now_s();
    if (g_interrupted) {
      /* Ctrl-C cancels the goal, as `pivot move` does; then the final state is awaited. */
      g_interrupted = 0;
      if (tr.accepted && !cancel_sent) {
        opt.cancel_after_s = now - tr.accepted_at;
      } else {
        fprintf(stderr, "interrupted\n");
        break;
      }
    }
    if (now - t0 > opt.timeout_s) {
      fprintf(stderr, "no final state for goal %s within %.0f s\n", goal.goal_id, opt.timeout_s);
      break;
    }
    if (tr.accepted && !cancel_sent && opt.cancel_after_s >= 0.0 &&
        now - tr.accepted_at >= opt.cancel_after_s) {
      pivot_api_CancelGoal cancel;
      memset(&cancel, 0, sizeof cancel);
      cyc_copy_bounded(cancel.goal_id, sizeof cancel.goal_id, goal.goal_id);
      wrc = dds_write(w_cancel, &cancel);
      if (wrc < 0) {
        cyc_report("dds_write(CancelGoal)", wrc);
        rc = CYC_EXIT_USAGE;
        break;
      }
      cancel_sent = true;
      printf("cancel sent at t+%.3f s\n", now - t0);
      fflush(stdout);
    }
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    memset(samples, 0, sizeof samples);
    n = dds_take(r_state, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n && !tr.terminal; ++i) {
      const pivot_api_GoalState *s = samples[i];
      if (!infos[i].valid_data || strcmp(s->goal_id, goal.goal_id) != 0) continue;
      const double t = cyc_now_s() - t0;
      printf("goal %s: %-9s steps %u/%u box (%.4f, %.4f, %.4f) t+%.3f s%s%s%s\n", s->goal_id,
             status_name(s->status), s->steps_done, s->steps_planned, s->box.x, s->box.y,
             s->box.yaw, t, s->reason[0] ? " reason \"" : "", s->reason,
             s->reason[0] ? "\"" : "");
      fflush(stdout);
      const bool lenient = !opt.strict && history == 0;
      const char *bad = check_order(&tr, s->status, lenient);
      if (bad != NULL) {
        fprintf(stderr, "protocol violation: %s (%s after %s)\n", bad, status_name(s->status),
                tr.count ? status_name(tr.last) : "nothing");
        rc = CYC_EXIT_PROTOCOL;
        tr.terminal = true;
        break;
      }
      ++tr.count;
      tr.last = s->status;
      if (!tr.answered && s->status != pivot_api_GOAL_ACCEPTED &&
          s->status != pivot_api_GOAL_REJECTED) {
        printf("(ACCEPTED not received: the gateway's writer matched this reader after "
               "replacing it; --strict makes this an error)\n");
        tr.answered = true;
        tr.accepted = true;
        tr.accepted_at = cyc_now_s();
      }
      if (s->status == pivot_api_GOAL_ACCEPTED || s->status == pivot_api_GOAL_REJECTED) {
        tr.answered = true;
        tr.accepted = s->status == pivot_api_GOAL_ACCEPTED;
        tr.accepted_at = cyc_now_s();
      }
      if (is_terminal(s->status)) {
        tr.terminal = true;
        rc = exit_code_for(s->status);
        printf("result: %s%s%s\n", status_name(s->status), s->reason[0] ? ": " : "", s->reason);
      }
    }
    if (n > 0) dds_return_loan(r_state, samples, n);
  }

done:
  fflush(stdout);
  dds_delete(pp);
  return rc;
}
