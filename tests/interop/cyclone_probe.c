/* A second DDS vendor's view of a coop-dds run: Eclipse Cyclone DDS discovers the run's
 * endpoints through its built-in topics and prints one JSON line per endpoint whose topic
 * starts with the prefix (kind, topic, type, reliability, deadline, latency budget), then
 * {"endpoints": N} at the end. With --state TOPIC it also reads one sample of that agent-state
 * topic, through the type idlc made from the project's IDL, and prints its step. Its reader
 * matches by type name; with --type-information on it carries idlc's type information, as a
 * Cyclone application's reader does by default (no sample from Fast DDS 3.1.2 then).
 *
 * Only loopback: unicast discovery to 127.0.0.1, no multicast, as every coop-dds participant.
 *
 *   cyclone_probe --domain D --prefix P --seconds S [--state P/agent_1/state]
 *                 [--type-information on|off]
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#ifdef COOP_PROBE_READS_STATE
#include "agent.h"
#endif

#define MAX_SAMPLES 64

static const char kConfig[] =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces>"
    "<NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";

static double durationS(dds_duration_t d) {
  return d == DDS_INFINITY ? -1.0 : (double)d * 1e-9;
}

/* One endpoint as a JSON line; a duration of -1 is infinite. */
static void printEndpoint(const char* kind, const dds_builtintopic_endpoint_t* e) {
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
  dds_duration_t blocking = 0;
  dds_duration_t deadline = DDS_INFINITY;
  dds_duration_t budget = 0;
  dds_qget_reliability(e->qos, &reliability, &blocking);
  dds_qget_deadline(e->qos, &deadline);
  dds_qget_latency_budget(e->qos, &budget);
  printf(
      "{\"kind\": \"%s\", \"topic\": \"%s\", \"type\": \"%s\", \"reliability\": \"%s\", "
      "\"deadline_s\": %.9g, \"latency_budget_s\": %.9g}\n",
      kind, e->topic_name, e->type_name,
      reliability == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort", durationS(deadline),
      durationS(budget));
}

/* Takes what the built-in reader has; the number of new endpoints of the prefix that are not
 * this probe's own (its state reader). */
static int takeEndpoints(dds_entity_t reader, const char* kind, const char* prefix,
                         const dds_guid_t* own) {
  void* samples[MAX_SAMPLES] = {NULL};
  dds_sample_info_t infos[MAX_SAMPLES];
  const dds_return_t n = dds_take(reader, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
  int found = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    const dds_builtintopic_endpoint_t* e = samples[i];
    if (infos[i].valid_data && strncmp(e->topic_name, prefix, strlen(prefix)) == 0 &&
        memcmp(&e->participant_key, own, sizeof *own) != 0) {
      printEndpoint(kind, e);
      ++found;
    }
  }
  if (n > 0) {
    dds_return_loan(reader, samples, n);
  }
  return found;
}

#ifdef COOP_PROBE_READS_STATE
/* The step of the first valid sample of the state topic, or -1.
 *
 * Unless `typed_reader`, the reader's topic is idlc's descriptor without its XTypes type
 * information, so that Cyclone matches a writer by type name. With type information, Cyclone
 * 0.10.5 asks a Fast DDS 3.1.2 writer for its minimal type object, Fast DDS answers with the
 * complete one, the minimal type stays unresolved and nothing matches (docs/dynamic_types.md,
 * Another vendor). Fast DDS 2.9.1 announces no type information by default: there the match
 * is by name anyway. */
static long long readOneState(dds_entity_t participant, const char* topic_name, dds_time_t until,
                              int typed_reader) {
  const dds_topic_descriptor_t* typed = &coop_msg_AgentStateMsg_desc;
  const dds_topic_descriptor_t by_name = {
      .m_size = typed->m_size,
      .m_align = typed->m_align,
      .m_flagset = typed->m_flagset & ~(uint32_t)DDS_TOPIC_XTYPES_METADATA,
      .m_nkeys = typed->m_nkeys,
      .m_typename = typed->m_typename,
      .m_keys = typed->m_keys,
      .m_nops = typed->m_nops,
      .m_ops = typed->m_ops,
      .m_meta = typed->m_meta,
      .restrict_data_representation = typed->restrict_data_representation,
  };
  const dds_entity_t topic =
      dds_create_topic(participant, typed_reader ? typed : &by_name, topic_name, NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  /* A writer's latency budget matches only readers that allow at least as much. */
  dds_qset_latency_budget(qos, DDS_SECS(1));
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  while (dds_time() < until) {
    coop_msg_AgentStateMsg sample;
    void* samples[1] = {&sample};
    dds_sample_info_t info;
    memset(&sample, 0, sizeof sample);
    if (dds_take(reader, samples, &info, 1, 1) > 0 && info.valid_data) {
      return (long long)sample.header.sequence;
    }
    dds_sleepfor(DDS_MSECS(1));
  }
  return -1;
}
#endif

static void usage(const char* why) {
  fprintf(stderr,
          "cyclone_probe: %s\nusage: cyclone_probe --domain D --prefix P --seconds S "
          "[--state TOPIC] [--type-information on|off]\n",
          why);
  exit(2);
}

int main(int argc, char** argv) {
  long domain = -1;
  const char* prefix = NULL;
  const char* state_topic = NULL;
  int typed_reader = 0;
  double seconds = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (strcmp(argv[i], "--domain") == 0) {
      domain = strtol(argv[i + 1], NULL, 10);
    } else if (strcmp(argv[i], "--prefix") == 0) {
      prefix = argv[i + 1];
    } else if (strcmp(argv[i], "--seconds") == 0) {
      seconds = strtod(argv[i + 1], NULL);
    } else if (strcmp(argv[i], "--state") == 0) {
      state_topic = argv[i + 1];
    } else if (strcmp(argv[i], "--type-information") == 0) {
      if (strcmp(argv[i + 1], "on") != 0 && strcmp(argv[i + 1], "off") != 0) {
        usage("--type-information takes on or off");
      }
      typed_reader = strcmp(argv[i + 1], "on") == 0;
    } else {
      usage("unknown option");
    }
  }
  if (domain < 0 || domain > 232 || prefix == NULL || !(seconds > 0.0)) {
    usage("--domain 0..232, --prefix and a positive --seconds are needed");
  }
  if (dds_create_domain((dds_domainid_t)domain, kConfig) < 0) {
    usage("Cyclone DDS refused the loopback configuration");
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    usage("no participant");
  }
  const dds_entity_t publications =
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL);
  const dds_entity_t subscriptions =
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, NULL, NULL);
  const dds_time_t until = dds_time() + (dds_duration_t)(seconds * 1e9);
  long long step = -1;
  int endpoints = 0;
#ifdef COOP_PROBE_READS_STATE
  if (state_topic != NULL) {
    step = readOneState(participant, state_topic, until, typed_reader);
  }
#else
  if (state_topic != NULL) {
    usage("--state needs a probe built with the project's types (idlc)");
  }
#endif
  dds_guid_t own;
  dds_get_guid(participant, &own);
  do { /* at least once: the built-in readers keep what was discovered meanwhile */
    endpoints += takeEndpoints(publications, "publication", prefix, &own);
    endpoints += takeEndpoints(subscriptions, "subscription", prefix, &own);
    dds_sleepfor(DDS_MSECS(20));
  } while (dds_time() < until);
  printf("{\"endpoints\": %d, \"state_step\": %lld}\n", endpoints, step);
  dds_delete(participant);
  return 0;
}
