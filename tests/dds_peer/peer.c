/* An independent DDS peer for tests/test_dds.cpp (DdsTypes.*): plain Cyclone C, no apnav code, its
 * std_msgs/String type compiled by idlc from an IDL of its own (PEER_IDL_HEADER). Modes:
 *   writer TOPIC: publishes "peer N" on TOPIC for up to 10 s, printing "matched" once a reader matches;
 *   reader TOPIC: prints "matched" once a writer matches and "got TEXT" for the first sample (10 s).
 * The domain and interfaces come from CYCLONEDDS_URI (the test passes apnav's loopback configuration). */
#include <dds/dds.h>
#include <stdio.h>
#include <string.h>
#include PEER_IDL_HEADER

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s writer|reader DOMAIN TOPIC\n", argv[0]);
    return 2;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)atoi(argv[2]), NULL, NULL);
  const dds_entity_t topic = dds_create_topic(participant, &std_msgs_msg_dds__String__desc, argv[3], NULL, NULL);
  if (participant < 0 || topic < 0) return 3;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  int matched = 0;
  if (strcmp(argv[1], "writer") == 0) {
    const dds_entity_t w = dds_create_writer(participant, topic, qos, NULL);
    for (int i = 0; i < 200; ++i) {
      dds_publication_matched_status_t st;
      dds_get_publication_matched_status(w, &st);
      if (st.current_count > 0 && !matched) {
        matched = 1;
        printf("matched\n");
        fflush(stdout);
      }
      char text[32];
      snprintf(text, sizeof text, "peer %d", i);
      std_msgs_msg_dds__String_ m = {text};
      dds_write(w, &m);
      dds_sleepfor(DDS_MSECS(50));
    }
  } else {
    const dds_entity_t r = dds_create_reader(participant, topic, qos, NULL);
    for (int i = 0; i < 200; ++i) {
      dds_subscription_matched_status_t st;
      dds_get_subscription_matched_status(r, &st);
      if (st.current_count > 0 && !matched) {
        matched = 1;
        printf("matched\n");
        fflush(stdout);
      }
      void* samples[1] = {NULL};
      dds_sample_info_t info[1];
      if (dds_take(r, samples, info, 1, 1) > 0 && info[0].valid_data) {
        printf("got %s\n", ((std_msgs_msg_dds__String_*)samples[0])->PEER_MEMBER);
        dds_return_loan(r, samples, 1);
        return 0;
      }
      dds_sleepfor(DDS_MSECS(50));
    }
  }
  dds_delete(participant);
  return 0;
}
