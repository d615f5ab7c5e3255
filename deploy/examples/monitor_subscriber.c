/* An outside reader of a running shoal swarm, in plain C against the Cyclone DDS C API and the
 * types idlc generates from idl/shoal.idl: it subscribes to the monitoring publication
 * (docs/topics.md, "The monitoring publication") and prints one line per sample it takes.
 *
 *   shoal-monitor-example --domain N [--samples N] [--timeout-s S]
 *
 * The monitoring publication is `shoal_Monitor` (type shoal::msg::GroundTruth) in partition
 * "monitor", best-effort, volatile, keep-last 1: a reader that falls behind sees only the
 * newest state, and the swarm never waits for it, not even for a reader whose process is
 * stopped (integration.topics_doc stops this one with SIGSTOP in the middle of a run).
 *
 * Prints `k t_s object_north_m object_east_m object_down_m bodies` per sample. Exits 0 once it
 * has taken --samples samples (default: until the sample marked last), 1 when --timeout-s
 * passes first (no swarm, or it ended), 2 for a bad command line. */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "shoal.h"

static int usage(const char* why) {
  fprintf(stderr, "shoal-monitor-example: %s\n"
                  "usage: shoal-monitor-example --domain N [--samples N] [--timeout-s S]\n",
          why);
  return 2;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char** argv) {
  long domain = -1, samples = 0;
  double timeout_s = 60.0;
  for (int i = 1; i < argc; i += 2) { /* every option is a name and its value */
    char* end = NULL;
    if (i + 1 >= argc) return usage("every option takes a value");
    const char* value = argv[i + 1];
    if (strcmp(argv[i], "--domain") == 0) {
      domain = strtol(value, &end, 10);
      if (*end != '\0' || domain < 0 || domain > 232) return usage("--domain: an integer in 0..232");
    } else if (strcmp(argv[i], "--samples") == 0) {
      samples = strtol(value, &end, 10);
      if (*end != '\0' || samples < 0) return usage("--samples: a count >= 0");
    } else if (strcmp(argv[i], "--timeout-s") == 0) {
      timeout_s = strtod(value, &end);
      if (*end != '\0' || !(timeout_s > 0.0)) return usage("--timeout-s: seconds > 0");
    } else {
      return usage("unknown option");
    }
  }
  if (domain < 0) return usage("--domain is required");

  dds_qos_t* qos = dds_create_qos();
  dds_qset_entity_name(qos, "monitor-example");
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, qos, NULL);
  dds_delete_qos(qos);
  if (participant < 0) {
    fprintf(stderr, "shoal-monitor-example: dds_create_participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  const dds_entity_t topic = dds_create_topic(participant, &shoal_msg_GroundTruth_desc, "shoal_Monitor", NULL, NULL);
  qos = dds_create_qos();
  dds_qset_partition1(qos, "monitor");
  const dds_entity_t subscriber = dds_create_subscriber(participant, qos, NULL);
  dds_delete_qos(qos);
  qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t reader = dds_create_reader(subscriber, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || subscriber < 0 || reader < 0) {
    fprintf(stderr, "shoal-monitor-example: could not create the topic, subscriber or reader\n");
    dds_delete(participant);
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS);
  dds_waitset_attach(waitset, reader, 0);

  const double deadline = now_s() + timeout_s;
  long taken = 0;
  int done = 0;
  while (!done && now_s() < deadline) {
    dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(200));
    void* buffer[1] = {NULL};
    dds_sample_info_t info;
    while (!done && dds_take(reader, buffer, &info, 1, 1) > 0) {
      if (info.valid_data) {
        const shoal_msg_GroundTruth* truth = buffer[0];
        const shoal_msg_BodyState* object = NULL;
        for (uint32_t b = 0; b < truth->bodies._length; ++b) {
          if (truth->bodies._buffer[b].kind == shoal_msg_BODY_OBJECT) object = &truth->bodies._buffer[b];
        }
        if (object != NULL) {
          printf("%u %.3f %.4f %.4f %.4f %u\n", truth->k, truth->t, object->p_W[0], object->p_W[1], object->p_W[2],
                 truth->bodies._length);
        } else {
          printf("%u %.3f - - - %u\n", truth->k, truth->t, truth->bodies._length);
        }
        fflush(stdout);
        ++taken;
        done = truth->last || (samples > 0 && taken >= samples);
      }
      dds_return_loan(reader, buffer, 1);
    }
  }
  dds_delete(participant);
  fprintf(stderr, "shoal-monitor-example: %ld sample(s) taken\n", taken);
  return done ? 0 : 1;
}
