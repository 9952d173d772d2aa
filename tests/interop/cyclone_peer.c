/* A Cyclone DDS peer of a skein swarm, built with Cyclone's idlc from idl/skein.idl: proof that
 * another vendor reads skein's states and mission, and a hostile writer for its forged states.
 *
 *   skein-cyclone-peer read  --domain D --agents N --seconds S --out F.json [security options]
 *   skein-cyclone-peer forge --domain D --agent I --seconds S --deadline-ms M --partition P
 *
 * read: one reader per skein/state/<i> (partition "*", best effort, no DEADLINE, so it matches any
 * writer) and a reliable TRANSIENT_LOCAL reader of skein/mission; writes what it saw as JSON when
 * every agent has published the mission's last step, or after S seconds.
 * forge: a writer on skein/state/<I>, reliable, offering DEADLINE M ms (skein's timed readers
 * refuse a writer without a compatible one), that publishes states of agent I at kForgedX metres
 * every 10 ms from partition P, i.e. from an identity that is not agent I's. Security: --pki DIR
 * --identity NAME (DIR/ca.pem, DIR/governance.p7s, DIR/NAME/{cert,key}.pem,
 * DIR/NAME/permissions.p7s, as skein-pki makes them) and --security-lib-dir for the plugins. */
#include <dds/dds.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "skein.h"

#ifndef SKEIN_CYCLONE_SECURITY_LIB_DIR
#define SKEIN_CYCLONE_SECURITY_LIB_DIR ""
#endif

enum { kMaxAgents = 256 };
/* The forged position: far from any formation of the test scenarios, so its use would show. */
static const double kForgedX = 123.456;
/* Positions beyond this are not sane for the test scenarios [m]. */
static const double kSanePositionM = 1000.0;

typedef struct Options {
  const char* mode;
  int domain;
  int agents;
  int agent;
  double seconds;
  const char* out;
  const char* partition;
  double deadline_ms;
  const char* pki;
  const char* identity;
  const char* security_lib_dir;
} Options;

typedef struct AgentSeen {
  long count;
  long insane;
  long wrong_id;
  long long min_step;
  long long max_step;
  long forged; /* samples with the forged position (a forger's): counted apart from the rest */
} AgentSeen;

static void Usage(FILE* f) {
  fprintf(f,
          "usage: skein-cyclone-peer read --domain D --agents N --seconds S --out F.json\n"
          "       skein-cyclone-peer forge --domain D --agent I --seconds S --deadline-ms M"
          " --partition P\n"
          "options for both: --pki DIR --identity NAME [--security-lib-dir DIR] (DDS Security)\n");
}

static bool ParseInt(const char* s, int lo, int hi, int* out) {
  char* end = NULL;
  const long v = strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < lo || v > hi) return false;
  *out = (int)v;
  return true;
}

static bool ParsePositive(const char* s, double* out) {
  char* end = NULL;
  const double v = strtod(s, &end);
  if (end == s || *end != '\0' || !(v > 0) || !isfinite(v)) return false;
  *out = v;
  return true;
}

/* Returns 0 on success, 2 on a usage error (after printing why). */
static int ParseOptions(int argc, char** argv, Options* o) {
  memset(o, 0, sizeof *o);
  o->domain = -1;
  o->security_lib_dir = SKEIN_CYCLONE_SECURITY_LIB_DIR;
  if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
    Usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 1;
  }
  o->mode = argv[1];
  if (strcmp(o->mode, "read") != 0 && strcmp(o->mode, "forge") != 0) {
    fprintf(stderr, "skein-cyclone-peer: unknown mode '%s'\n", o->mode);
    return 2;
  }
  for (int k = 2; k < argc; k += 2) {
    const char* key = argv[k];
    const char* value = k + 1 < argc ? argv[k + 1] : NULL;
    if (value == NULL) {
      fprintf(stderr, "skein-cyclone-peer: %s needs a value\n", key);
      return 2;
    }
    bool ok = true;
    if (strcmp(key, "--domain") == 0)
      ok = ParseInt(value, 0, 232, &o->domain);
    else if (strcmp(key, "--agents") == 0)
      ok = ParseInt(value, 1, kMaxAgents, &o->agents);
    else if (strcmp(key, "--agent") == 0)
      ok = ParseInt(value, 1, kMaxAgents, &o->agent);
    else if (strcmp(key, "--seconds") == 0)
      ok = ParsePositive(value, &o->seconds);
    else if (strcmp(key, "--deadline-ms") == 0)
      ok = ParsePositive(value, &o->deadline_ms);
    else if (strcmp(key, "--out") == 0)
      o->out = value;
    else if (strcmp(key, "--partition") == 0)
      o->partition = value;
    else if (strcmp(key, "--pki") == 0)
      o->pki = value;
    else if (strcmp(key, "--identity") == 0)
      o->identity = value;
    else if (strcmp(key, "--security-lib-dir") == 0)
      o->security_lib_dir = value;
    else {
      fprintf(stderr, "skein-cyclone-peer: unknown option %s\n", key);
      return 2;
    }
    if (!ok) {
      fprintf(stderr, "skein-cyclone-peer: bad value '%s' for %s\n", value, key);
      return 2;
    }
  }
  const bool reading = strcmp(o->mode, "read") == 0;
  if (o->domain < 0 || o->seconds <= 0 || (reading && (o->agents == 0 || o->out == NULL)) ||
      (!reading && (o->agent == 0 || o->deadline_ms <= 0 || o->partition == NULL)) ||
      ((o->pki == NULL) != (o->identity == NULL))) {
    fprintf(stderr, "skein-cyclone-peer: missing options\n");
    Usage(stderr);
    return 2;
  }
  return 0;
}

static void SetFileProperty(dds_qos_t* qos, const char* name, const char* dir, const char* sub,
                            const char* file) {
  char value[4096];
  snprintf(value, sizeof value, "file:%s/%s%s%s", dir, sub, sub[0] ? "/" : "", file);
  dds_qset_prop(qos, name, value);
}

static void SetLibrary(dds_qos_t* qos, const char* plugin, const char* lib_dir, const char* lib,
                       const char* init, const char* finalize) {
  char name[128];
  char value[4096];
  snprintf(name, sizeof name, "dds.sec.%s.library.path", plugin);
  if (lib_dir[0] != '\0') {
    snprintf(value, sizeof value, "%s/lib%s.so", lib_dir, lib);
  } else {
    snprintf(value, sizeof value, "%s", lib);
  }
  dds_qset_prop(qos, name, value);
  snprintf(name, sizeof name, "dds.sec.%s.library.init", plugin);
  dds_qset_prop(qos, name, init);
  snprintf(name, sizeof name, "dds.sec.%s.library.finalize", plugin);
  dds_qset_prop(qos, name, finalize);
}

/* DDS Security of the participant, from a skein-pki directory (the standard builtin plugins). */
static void SetSecurity(dds_qos_t* qos, const Options* o) {
  SetLibrary(qos, "auth", o->security_lib_dir, "dds_security_auth", "init_authentication",
             "finalize_authentication");
  SetLibrary(qos, "crypto", o->security_lib_dir, "dds_security_crypto", "init_crypto",
             "finalize_crypto");
  SetLibrary(qos, "access", o->security_lib_dir, "dds_security_ac", "init_access_control",
             "finalize_access_control");
  SetFileProperty(qos, "dds.sec.auth.identity_ca", o->pki, "", "ca.pem");
  SetFileProperty(qos, "dds.sec.auth.identity_certificate", o->pki, o->identity, "cert.pem");
  SetFileProperty(qos, "dds.sec.auth.private_key", o->pki, o->identity, "key.pem");
  SetFileProperty(qos, "dds.sec.access.permissions_ca", o->pki, "", "ca.pem");
  SetFileProperty(qos, "dds.sec.access.governance", o->pki, "", "governance.p7s");
  SetFileProperty(qos, "dds.sec.access.permissions", o->pki, o->identity, "permissions.p7s");
}

static dds_entity_t CreateParticipant(const Options* o) {
  dds_qos_t* qos = dds_create_qos();
  if (o->pki != NULL) SetSecurity(qos, o);
  const dds_entity_t p = dds_create_participant((dds_domainid_t)o->domain, qos, NULL);
  dds_delete_qos(qos);
  if (p < 0) fprintf(stderr, "skein-cyclone-peer: no participant: %s\n", dds_strretcode(-p));
  return p;
}

static double Now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static bool Finite3(const skein_msg_Vec3* v) {
  return isfinite(v->x) && isfinite(v->y) && isfinite(v->z);
}

static void Record(AgentSeen* seen, int agent, const skein_msg_AgentState* s) {
  if (s->pos.x == kForgedX) {
    seen->forged += 1;
    return;
  }
  seen->count += 1;
  if ((int)s->id != agent) seen->wrong_id += 1;
  const bool sane = Finite3(&s->pos) && Finite3(&s->vel) && Finite3(&s->input) && s->step >= 0 &&
                    fabs(s->pos.x) < kSanePositionM && fabs(s->pos.y) < kSanePositionM &&
                    fabs(s->pos.z) < kSanePositionM;
  if (!sane) seen->insane += 1;
  if (seen->count == 1 || s->step < seen->min_step) seen->min_step = s->step;
  if (seen->count == 1 || s->step > seen->max_step) seen->max_step = s->step;
}

/* Every agent has published the mission's last step. */
static bool AllFinished(const AgentSeen* seen, int agents, long long last_step) {
  for (int i = 0; i < agents; ++i) {
    if (seen[i].count == 0 || seen[i].max_step < last_step) return false;
  }
  return true;
}

static int Read(const Options* o) {
  const dds_entity_t participant = CreateParticipant(o);
  if (participant < 0) return 1;
  dds_qos_t* sub_qos = dds_create_qos();
  const char* everything[] = {"*"};
  dds_qset_partition(sub_qos, 1, everything);
  const dds_entity_t subscriber = dds_create_subscriber(participant, sub_qos, NULL);
  dds_delete_qos(sub_qos);

  dds_entity_t readers[kMaxAgents];
  dds_qos_t* state_qos = dds_create_qos();
  dds_qset_reliability(state_qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(state_qos, DDS_HISTORY_KEEP_LAST, 64);
  for (int i = 1; i <= o->agents; ++i) {
    char name[64];
    snprintf(name, sizeof name, "skein/state/%d", i);
    const dds_entity_t topic =
        dds_create_topic(participant, &skein_msg_AgentState_desc, name, NULL, NULL);
    readers[i - 1] = dds_create_reader(subscriber, topic, state_qos, NULL);
    if (topic < 0 || readers[i - 1] < 0) {
      fprintf(stderr, "skein-cyclone-peer: no reader for %s\n", name);
      return 1;
    }
  }
  dds_delete_qos(state_qos);
  dds_qos_t* mission_qos = dds_create_qos();
  dds_qset_reliability(mission_qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(mission_qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(mission_qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t mission_topic =
      dds_create_topic(participant, &skein_msg_Mission_desc, "skein/mission", NULL, NULL);
  const dds_entity_t mission_reader =
      dds_create_reader(subscriber, mission_topic, mission_qos, NULL);
  dds_delete_qos(mission_qos);
  if (mission_reader < 0) {
    fprintf(stderr, "skein-cyclone-peer: no mission reader\n");
    return 1;
  }

  AgentSeen seen[kMaxAgents];
  memset(seen, 0, sizeof seen);
  bool mission = false;
  skein_msg_Mission m;
  memset(&m, 0, sizeof m);
  enum { kBatch = 32 };
  void* samples[kBatch];
  dds_sample_info_t infos[kBatch];
  const double end = Now() + o->seconds;
  while (Now() < end && !(mission && AllFinished(seen, o->agents, m.start_step + m.num_steps))) {
    for (int i = 1; i <= o->agents; ++i) {
      memset(samples, 0, sizeof samples);
      const int n = dds_take(readers[i - 1], samples, infos, kBatch, kBatch);
      for (int k = 0; k < n; ++k) {
        if (infos[k].valid_data) Record(&seen[i - 1], i, samples[k]);
      }
      if (n > 0) dds_return_loan(readers[i - 1], samples, n);
    }
    void* ms[1] = {NULL};
    dds_sample_info_t mi[1];
    if (dds_take(mission_reader, ms, mi, 1, 1) == 1) {
      if (mi[0].valid_data) {
        const skein_msg_Mission* got = ms[0];
        m.revision = got->revision;
        m.num_agents = got->num_agents;
        m.num_steps = got->num_steps;
        m.start_step = got->start_step;
        m.start_time_ns = got->start_time_ns;
        mission = true;
      }
      dds_return_loan(mission_reader, ms, 1);
    }
    dds_sleepfor(DDS_MSECS(5));
  }

  FILE* f = fopen(o->out, "w");
  if (f == NULL) {
    perror(o->out);
    return 1;
  }
  fprintf(f, "{\"mission\": ");
  if (mission) {
    fprintf(f,
            "{\"revision\": %u, \"num_agents\": %u, \"start_step\": %lld, \"num_steps\": %lld, "
            "\"start_time_ns\": %lld}",
            m.revision, m.num_agents, (long long)m.start_step, (long long)m.num_steps,
            (long long)m.start_time_ns);
  } else {
    fprintf(f, "null");
  }
  fprintf(f, ", \"states\": {");
  for (int i = 1; i <= o->agents; ++i) {
    const AgentSeen* s = &seen[i - 1];
    fprintf(f,
            "%s\"%d\": {\"count\": %ld, \"insane\": %ld, \"wrong_id\": %ld, \"forged\": %ld, "
            "\"min_step\": %lld, \"max_step\": %lld}",
            i > 1 ? ", " : "", i, s->count, s->insane, s->wrong_id, s->forged, s->min_step,
            s->max_step);
  }
  fprintf(f, "}}\n");
  fclose(f);
  dds_delete(participant);
  return 0;
}

static int Forge(const Options* o) {
  const dds_entity_t participant = CreateParticipant(o);
  if (participant < 0) return 1;
  dds_qos_t* pub_qos = dds_create_qos();
  const char* partitions[] = {o->partition};
  dds_qset_partition(pub_qos, 1, partitions);
  const dds_entity_t publisher = dds_create_publisher(participant, pub_qos, NULL);
  dds_delete_qos(pub_qos);
  char name[64];
  snprintf(name, sizeof name, "skein/state/%d", o->agent);
  const dds_entity_t topic =
      dds_create_topic(participant, &skein_msg_AgentState_desc, name, NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);
  dds_qset_deadline(qos, (dds_duration_t)(o->deadline_ms * 1e6));
  const dds_entity_t writer = dds_create_writer(publisher, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || writer < 0) {
    fprintf(stderr, "skein-cyclone-peer: no writer for %s\n", name);
    return 1;
  }
  long written = 0;
  long long step = 0;
  const double end = Now() + o->seconds;
  while (Now() < end) {
    struct timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    skein_msg_AgentState s;
    memset(&s, 0, sizeof s);
    s.id = (uint32_t)o->agent;
    s.step = step++;
    s.source_time_ns = (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
    s.pos.x = kForgedX;
    s.internal_delay = -1;
    s.flags = 1; /* kStateFlagRunning */
    if (dds_write(writer, &s) == DDS_RETCODE_OK) written += 1;
    dds_sleepfor(DDS_MSECS(10));
  }
  printf("{\"written\": %ld}\n", written);
  dds_delete(participant);
  return 0;
}

int main(int argc, char** argv) {
  Options o;
  const int parsed = ParseOptions(argc, argv, &o);
  if (parsed == 1) return 0; /* --help */
  if (parsed != 0) return parsed;
  return strcmp(o.mode, "read") == 0 ? Read(&o) : Forge(&o);
}
