/* astrodeck_cyclone_subscriber: another team's subscriber, built with Cyclone DDS (Debian's
 * cyclonedds-dev 0.10 and its idlc) from astrodeck's own IDL files (idl/ship.idl). It reads
 * the fused ShipAttitude and every RadarMountAttitude that the Fast DDS fusion service
 * publishes, and prints one line each (stdout, flushed):
 *
 *   matched ship_attitude          once fusion's writer is matched
 *   ship STATUS MASK UTC_NS HEADING PITCH ROLL      (degrees, as astrodeck_attitude_consumer)
 *   mount ID STATUS UTC_NS HEADING PITCH ROLL
 *
 *   astrodeck_cyclone_subscriber DOMAIN SECONDS
 *
 * Runs for SECONDS or until SIGTERM. The QoS asked for matches astrodeck's stream profile:
 * reliable, volatile, keep last 10 (docs/integration.md). */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "ship.h"

static volatile sig_atomic_t stop = 0;
static void on_signal(int sig) {
  (void)sig;
  stop = 1;
}

static const char* status_name(astrodeck_msg_SolutionStatus status) {
  switch (status) {
    case astrodeck_msg_SOLUTION_OK: return "OK";
    case astrodeck_msg_SOLUTION_DEGRADED: return "DEGRADED";
    case astrodeck_msg_SOLUTION_STALE: return "STALE";
    case astrodeck_msg_SOLUTION_NO_SOLUTION: return "NO_SOLUTION";
    default: return "UNKNOWN";
  }
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: astrodeck_cyclone_subscriber DOMAIN SECONDS\n");
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]);
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);

  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "astrodeck_cyclone_subscriber: dds_create_participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  /* The topic names and type names are astrodeck's (docs/dds.md); the types are @final. */
  const dds_entity_t ship_topic =
      dds_create_topic(participant, &astrodeck_msg_ShipAttitude_desc, "astrodeck/ship_attitude", NULL, NULL);
  const dds_entity_t mount_topic =
      dds_create_topic(participant, &astrodeck_msg_RadarMountAttitude_desc, "astrodeck/radar_mount_attitude", NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t ships = dds_create_reader(participant, ship_topic, qos, NULL);
  const dds_entity_t mounts = dds_create_reader(participant, mount_topic, qos, NULL);
  dds_delete_qos(qos);
  if (ship_topic < 0 || mount_topic < 0 || ships < 0 || mounts < 0) {
    fprintf(stderr, "astrodeck_cyclone_subscriber: cannot create the topics or readers\n");
    dds_delete(participant);
    return 2;
  }

  int matched_reported = 0;
  long ship_count = 0, mount_count = 0;
  const dds_time_t end = dds_time() + (dds_time_t)(seconds * 1e9);
  while (!stop && dds_time() < end) {
    if (!matched_reported) {
      dds_subscription_matched_status_t matched;
      if (dds_get_subscription_matched_status(ships, &matched) == DDS_RETCODE_OK && matched.current_count > 0) {
        printf("matched ship_attitude\n");
        fflush(stdout);
        matched_reported = 1;
      }
    }
    void* samples[16] = {NULL};
    dds_sample_info_t infos[16];
    int n = dds_take(ships, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      const astrodeck_msg_ShipAttitude* m = samples[i];
      if (!infos[i].valid_data || m->source_id != astrodeck_msg_SOURCE_ID_FUSED) continue;
      ++ship_count;
      printf("ship %s %u %lld %.9f %.9f %.9f\n", status_name(m->status), m->heads_used_mask,
             (long long)m->utc_unix_ns, m->heading_deg, m->pitch_deg, m->roll_deg);
    }
    if (n > 0) dds_return_loan(ships, samples, n);
    void* mount_samples[16] = {NULL};
    n = dds_take(mounts, mount_samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      const astrodeck_msg_RadarMountAttitude* m = mount_samples[i];
      if (!infos[i].valid_data) continue;
      ++mount_count;
      printf("mount %u %s %lld %.9f %.9f %.9f\n", m->mount_id, status_name(m->status), (long long)m->utc_unix_ns,
             m->heading_deg, m->pitch_deg, m->roll_deg);
    }
    if (n > 0) dds_return_loan(mounts, mount_samples, n);
    fflush(stdout);
    dds_sleepfor(DDS_MSECS(10));
  }
  printf("summary ships=%ld mounts=%ld\n", ship_count, mount_count);
  fflush(stdout);
  dds_delete(participant);
  return 0;
}
