/* vacgrasp_subscriber: follows a vacgrasp cell over DDS, as a DDS-capable PLC
 * runtime or an HMI panel would: GraspCommand (/vacgrasp/grasps), VacuumStatus
 * (/gripper/status) and the cycle state CellStatus (/cell/status). One
 * fixed-format line per sample on stdout (or CSV with --csv), events (a
 * publisher matched, silent, lost) on stdout too, in the same format.
 *
 * Built by idlc from the vacgrasp IDL and Cyclone DDS's C API only
 * (CMakeLists.txt next to this file). The formats: docs/integration.md.
 *
 * Exit codes: 0 done (--duration / --count reached, or SIGINT), 1 DDS error,
 * 2 usage, 3 a publisher was lost and --exit-on-lost was given.
 */
#include <dds/dds.h>

#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "CellStatus.h"
#include "GraspCommand.h"
#include "VacuumStatus.h"

enum { kGrasps, kGripper, kCell, kTopics };

typedef struct {
  const char *kind;              /* GRASPS, GRIPPER, CELL */
  const char *name;              /* the DDS topic name */
  const dds_topic_descriptor_t *desc;
  dds_entity_t reader;
  int publishers;                /* matched writers now */
  bool ever_matched;
  double last_sample_s;          /* monotonic; 0 = none yet */
  double silent_since_s;         /* when silence began to be measured */
  bool silent_reported;
  unsigned long samples;
} Topic;

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) { (void)sig; g_stop = 1; }

static double mono_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}
static double wall_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}
static void stamp(char *out, size_t n, const vg_Time *t) {
  snprintf(out, n, "%d.%09u", (int)t->sec, (unsigned)t->nanosec);
}

static const char *gripper_state(vg_GripperState s) {
  switch (s) {
    case vg_GRIPPER_IDLE: return "IDLE";
    case vg_GRIPPER_EVACUATING: return "EVACUATING";
    case vg_GRIPPER_HOLDING: return "HOLDING";
    case vg_GRIPPER_RELEASED: return "RELEASED";
    case vg_GRIPPER_FAULT: return "FAULT";
  }
  return "UNKNOWN";
}
static const char *cell_state(vg_CellState s) {
  static const char *names[] = {"IDLE", "WAIT_FRAME", "WAIT_PLAN", "PLANNED", "GRASPING",
                                "LIFTING", "PLACING", "ATTEMPT_FAILED", "DONE", "FAILED"};
  return (unsigned)s < sizeof names / sizeof names[0] ? names[s] : "UNKNOWN";
}

/* CSV fields never contain a comma or a quote unescaped. */
static void csv_text(const char *s) {
  putchar('"');
  for (; s && *s; ++s) {
    if (*s == '"') putchar('"');
    putchar(*s == '\n' ? ' ' : *s);
  }
  putchar('"');
}

static bool g_csv = false;

static void print_grasps(const vg_GraspCommand *m) {
  char t[32], src[32];
  stamp(t, sizeof t, &m->header.stamp);
  stamp(src, sizeof src, &m->header.source_stamp);
  /* The grasp picked first: the lowest rank. */
  const vg_Grasp *best = NULL;
  for (uint32_t i = 0; i < m->grasps._length; ++i)
    if (!best || m->grasps._buffer[i].rank < best->rank) best = &m->grasps._buffer[i];
  if (g_csv) {
    printf("GRASPS,%s,%llu,%s,,,%u,%u,", t, (unsigned long long)m->header.seq, src,
           best ? best->object_id : 0u, (unsigned)m->grasps._length);
    if (best)
      printf("%.6f,%.6f,%.6f,%d,%s,%.3f,", best->tcp_in_rcs.position.x, best->tcp_in_rcs.position.y,
             best->tcp_in_rcs.position.z, best->feasible ? 1 : 0,
             best->has_vacuum_level ? best->vacuum_level.name : "", best->has_vacuum_level ? best->vacuum_level.pressure_bar : 0.0);
    else
      printf(",,,,,,");
    csv_text(best ? best->reason : "");
    putchar('\n');
    return;
  }
  printf("%s GRASPS  seq=%llu src=%s n=%u", t, (unsigned long long)m->header.seq, src, (unsigned)m->grasps._length);
  if (best)
    printf(" first: obj=%u feasible=%d x=%.6f y=%.6f z=%.6f level=%s p_bar=%.3f", best->object_id,
           best->feasible ? 1 : 0, best->tcp_in_rcs.position.x, best->tcp_in_rcs.position.y,
           best->tcp_in_rcs.position.z, best->has_vacuum_level ? best->vacuum_level.name : "-",
           best->has_vacuum_level ? best->vacuum_level.pressure_bar : 0.0);
  putchar('\n');
}

static void print_gripper(const vg_VacuumStatus *m) {
  char t[32], src[32];
  stamp(t, sizeof t, &m->header.stamp);
  stamp(src, sizeof src, &m->header.source_stamp);
  if (g_csv) {
    /* flags: bit0 seal cup 1, bit1 seal cup 2, bit2 part present (the PLC's GRIPPER_BITS) */
    printf("GRIPPER,%s,%llu,%s,%s,%u,,,%.4f,%.4f,,%d,%s,%.4f,", t, (unsigned long long)m->header.seq, src,
           gripper_state(m->state), (unsigned)m->fault_code, m->cup_pressure_bar[0], m->cup_pressure_bar[1],
           (m->seal_ok[0] ? 1 : 0) | (m->seal_ok[1] ? 2 : 0) | (m->part_present ? 4 : 0),
           m->commanded_level ? m->commanded_level : "", m->commanded_pressure_bar);
    csv_text(m->fault_text);
    putchar('\n');
    return;
  }
  printf("%s GRIPPER seq=%llu state=%s cup1_bar=%.4f cup2_bar=%.4f seal=%d%d part=%d fault=%u\n", t,
         (unsigned long long)m->header.seq, gripper_state(m->state), m->cup_pressure_bar[0], m->cup_pressure_bar[1],
         m->seal_ok[0] ? 1 : 0, m->seal_ok[1] ? 1 : 0, m->part_present ? 1 : 0, (unsigned)m->fault_code);
}

static void print_cell(const vg_CellStatus *m) {
  char t[32], frame[32];
  stamp(t, sizeof t, &m->header.stamp);
  stamp(frame, sizeof frame, &m->frame_stamp);
  if (g_csv) {
    printf("CELL,%s,%llu,%s,%s,%d,%u,%u,%u,%llu,%u,%u,,,", t, (unsigned long long)m->header.seq, frame,
           cell_state(m->state), (int)m->code, (unsigned)m->job_id, (unsigned)m->object_count,
           (unsigned)m->request_id, (unsigned long long)m->grasp_seq, (unsigned)m->picks_ok, (unsigned)m->picks_failed);
    csv_text(m->text);
    putchar('\n');
    return;
  }
  printf("%s CELL    seq=%llu job=%u req=%u state=%s code=%d objects=%u grasp_seq=%llu frame=%s\n", t,
         (unsigned long long)m->header.seq, (unsigned)m->job_id, (unsigned)m->request_id, cell_state(m->state),
         (int)m->code, (unsigned)m->object_count, (unsigned long long)m->grasp_seq, frame);
}

static void event(const char *what, const Topic *topic, double value) {
  if (g_csv)
    printf("%s,%.9f,,,,,,,,,,,,%g,\"%s\"\n", what, wall_s(), value, topic->name);
  else
    printf("%.9f %-7s topic=%s %s=%g\n", wall_s(), what, topic->name,
           strcmp(what, "SILENT") == 0 ? "for_s" : "publishers", value);
}

static void usage(FILE *f) {
  fprintf(f,
          "usage: vacgrasp_subscriber [options]\n"
          "  --domain D          DDS domain id [0]\n"
          "  --peer ADDR         unicast discovery peer (repeatable); with --interface: no multicast\n"
          "  --interface ADDR    network interface address to use [Cyclone's default or CYCLONEDDS_URI]\n"
          "  --grasps-topic T    [/vacgrasp/grasps]   --gripper-topic T [/gripper/status]\n"
          "  --cell-topic T      [/cell/status]\n"
          "  --volatile          volatile readers (for writers that are not transient_local)\n"
          "  --csv               CSV lines (header first) instead of the text format\n"
          "  --silence-s S       report SILENT when a topic with a publisher got no sample for S s [0: off]\n"
          "  --exit-on-lost      exit 3 when a topic's last publisher goes away\n"
          "  --duration S        stop after S seconds [0: run until SIGINT]\n"
          "  --count N           stop after N samples [0: no limit]\n");
}

int main(int argc, char **argv) {
  int domain = 0;
  const char *peers[16];
  int n_peers = 0;
  const char *interface = NULL;
  bool volatile_readers = false, exit_on_lost = false;
  double silence_s = 0, duration_s = 0;
  unsigned long max_count = 0;
  Topic topics[kTopics] = {
      {"GRASPS", "/vacgrasp/grasps", &vg_GraspCommand_desc, 0, 0, false, 0, 0, false, 0},
      {"GRIPPER", "/gripper/status", &vg_VacuumStatus_desc, 0, 0, false, 0, 0, false, 0},
      {"CELL", "/cell/status", &vg_CellStatus_desc, 0, 0, false, 0, 0, false, 0},
  };
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define NEED_VALUE()                                              \
  if (!v) {                                                       \
    fprintf(stderr, "vacgrasp_subscriber: %s needs a value\n", a); \
    return 2;                                                     \
  }                                                               \
  ++i
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
    else if (!strcmp(a, "--domain")) { NEED_VALUE(); domain = atoi(v); }
    else if (!strcmp(a, "--peer")) { NEED_VALUE(); if (n_peers < 16) peers[n_peers++] = v; }
    else if (!strcmp(a, "--interface")) { NEED_VALUE(); interface = v; }
    else if (!strcmp(a, "--grasps-topic")) { NEED_VALUE(); topics[kGrasps].name = v; }
    else if (!strcmp(a, "--gripper-topic")) { NEED_VALUE(); topics[kGripper].name = v; }
    else if (!strcmp(a, "--cell-topic")) { NEED_VALUE(); topics[kCell].name = v; }
    else if (!strcmp(a, "--volatile")) volatile_readers = true;
    else if (!strcmp(a, "--csv")) g_csv = true;
    else if (!strcmp(a, "--exit-on-lost")) exit_on_lost = true;
    else if (!strcmp(a, "--silence-s")) { NEED_VALUE(); silence_s = atof(v); }
    else if (!strcmp(a, "--duration")) { NEED_VALUE(); duration_s = atof(v); }
    else if (!strcmp(a, "--count")) { NEED_VALUE(); max_count = strtoul(v, NULL, 10); }
    else {
      fprintf(stderr, "vacgrasp_subscriber: unknown option '%s'\n", a);
      usage(stderr);
      return 2;
    }
#undef NEED_VALUE
  }
  if (domain < 0 || domain > 232 || silence_s < 0 || duration_s < 0) {
    fprintf(stderr, "vacgrasp_subscriber: --domain: expected 0..232, --silence-s and --duration: >= 0\n");
    return 2;
  }
  setvbuf(stdout, NULL, _IOLBF, 0);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);

  /* Unicast discovery when asked (a host whose only interface is lo has no multicast). */
  if (interface || n_peers) {
    char config[4096];
    int len = snprintf(config, sizeof config, "<CycloneDDS><Domain Id=\"any\"><General>");
    if (interface)
      len += snprintf(config + len, sizeof config - len,
                      "<Interfaces><NetworkInterface address=\"%s\"/></Interfaces>", interface);
    len += snprintf(config + len, sizeof config - len, "<AllowMulticast>%s</AllowMulticast></General><Discovery>",
                    n_peers ? "false" : "default");
    len += snprintf(config + len, sizeof config - len, "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>");
    if (n_peers) {
      len += snprintf(config + len, sizeof config - len, "<Peers>");
      for (int i = 0; i < n_peers; ++i) len += snprintf(config + len, sizeof config - len, "<Peer address=\"%s\"/>", peers[i]);
      len += snprintf(config + len, sizeof config - len, "</Peers>");
    }
    snprintf(config + len, sizeof config - len, "</Discovery></Domain></CycloneDDS>");
    const dds_entity_t d = dds_create_domain((dds_domainid_t)domain, config);
    if (d < 0) {
      fprintf(stderr, "vacgrasp_subscriber: dds_create_domain: %s\n", dds_strretcode(d));
      return 1;
    }
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "vacgrasp_subscriber: dds_create_participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  dds_qos_t *qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, volatile_readers ? DDS_DURABILITY_VOLATILE : DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 32);
  const dds_entity_t waitset = dds_create_waitset(participant);
  for (int i = 0; i < kTopics; ++i) {
    const dds_entity_t topic = dds_create_topic(participant, topics[i].desc, topics[i].name, NULL, NULL);
    if (topic < 0) {
      fprintf(stderr, "vacgrasp_subscriber: topic %s: %s\n", topics[i].name, dds_strretcode(topic));
      return 1;
    }
    topics[i].reader = dds_create_reader(participant, topic, qos, NULL);
    if (topics[i].reader < 0) {
      fprintf(stderr, "vacgrasp_subscriber: reader %s: %s\n", topics[i].name, dds_strretcode(topics[i].reader));
      return 1;
    }
    dds_set_status_mask(topics[i].reader, DDS_DATA_AVAILABLE_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS);
    dds_waitset_attach(waitset, topics[i].reader, (dds_attach_t)i);
  }
  dds_delete_qos(qos);
  if (g_csv) printf("kind,stamp_s,seq,source_stamp_s,state,code,id,count,x,y,z,flags,level,value,text\n");

  const double start_s = mono_s();
  unsigned long total = 0;
  int rc = 0;
  while (!g_stop) {
    dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(100));
    const double now = mono_s();
    for (int i = 0; i < kTopics && !g_stop; ++i) {
      Topic *tp = &topics[i];
      dds_subscription_matched_status_t ms;
      if (dds_get_subscription_matched_status(tp->reader, &ms) == 0 && (int)ms.current_count != tp->publishers) {
        const int before = tp->publishers;
        tp->publishers = (int)ms.current_count;
        if (tp->publishers > 0) {
          tp->ever_matched = true;
          if (before == 0) tp->silent_since_s = now;
          event("MATCHED", tp, tp->publishers);
        } else {
          event("LOST", tp, 0);
          if (exit_on_lost) { rc = 3; g_stop = 1; }
        }
      }
      void *samples[16] = {NULL};
      dds_sample_info_t infos[16];
      int n;
      while ((n = dds_take(tp->reader, samples, infos, 16, 16)) > 0) {
        for (int k = 0; k < n; ++k) {
          if (!infos[k].valid_data) continue;
          ++tp->samples;
          ++total;
          tp->last_sample_s = now;
          tp->silent_reported = false;
          if (i == kGrasps) print_grasps(samples[k]);
          else if (i == kGripper) print_gripper(samples[k]);
          else print_cell(samples[k]);
        }
        dds_return_loan(tp->reader, samples, n);
        if (max_count && total >= max_count) g_stop = 1;
      }
      /* Silent: a publisher is matched, and nothing came for silence_s. */
      if (silence_s > 0 && tp->publishers > 0 && !tp->silent_reported) {
        const double since = tp->last_sample_s > tp->silent_since_s ? tp->last_sample_s : tp->silent_since_s;
        if (now - since >= silence_s) {
          event("SILENT", tp, now - since);
          tp->silent_reported = true;
        }
      }
    }
    if (duration_s > 0 && mono_s() - start_s >= duration_s) break;
  }
  dds_delete(participant);
  return rc;
}
