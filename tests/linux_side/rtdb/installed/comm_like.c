/* A team communication process in the manner of CAMBADA's comm: the sender frames its agent's
 * shared items (DB_comm_ini, DB_get with their lives), the receiver stores each record of a
 * team-mate's frame with DB_comm_put and, as CAMBADA's comm does, treats any result but the
 * record's size as an error. UDP over loopback instead of multicast over WiFi.
 * Usage: comm_like send PORT FRAMES | comm_like recv PORT FRAMES */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "rtdb.h"

#define BUFFER_SIZE 8192

struct frame_header {
  int number;  /* sending agent */
  int n_recs;
};

static int send_frames(int sock, struct sockaddr_in *to, int frames) {
  RTDBconf_var rec[MAX_RECS];
  char buf[BUFFER_SIZE];
  const int n = DB_comm_ini(rec);
  int f, i;
  if (n < 1) return 10;
  for (i = 0; i < n; ++i) { /* the robot's own processes would write these */
    char item[BUFFER_SIZE];
    memset(item, 'a' + i, sizeof item);
    if (DB_put(rec[i].id, item) != rec[i].size) return 11;
  }
  for (f = 0; f < frames; ++f) {
    struct frame_header h;
    size_t at = sizeof h;
    h.number = Whoami();
    h.n_recs = n;
    memcpy(buf, &h, sizeof h);
    for (i = 0; i < n; ++i) {
      int life;
      if (at + 3 * sizeof(int) + (size_t)rec[i].size > sizeof buf) return 12;
      memcpy(buf + at, &rec[i].id, sizeof(int));
      memcpy(buf + at + sizeof(int), &rec[i].size, sizeof(int));
      life = DB_get(Whoami(), rec[i].id, buf + at + 3 * sizeof(int));
      memcpy(buf + at + 2 * sizeof(int), &life, sizeof(int));
      at += 3 * sizeof(int) + (size_t)rec[i].size;
    }
    if (sendto(sock, buf, at, 0, (struct sockaddr *)to, sizeof *to) != (ssize_t)at) return 13;
    usleep(20000);
  }
  return 0;
}

static int receive_frames(int sock, int frames) {
  char buf[BUFFER_SIZE];
  int f, records = 0, from = -1, id0 = -1;
  for (f = 0; f < frames; ++f) {
    struct frame_header h;
    size_t at = sizeof h;
    int i;
    const ssize_t len = recv(sock, buf, sizeof buf, 0);
    if (len < (ssize_t)sizeof h) return 20;
    memcpy(&h, buf, sizeof h);
    from = h.number;
    for (i = 0; i < h.n_recs; ++i) {
      int id, size, life, got;
      memcpy(&id, buf + at, sizeof id);
      memcpy(&size, buf + at + sizeof(int), sizeof size);
      memcpy(&life, buf + at + 2 * sizeof(int), sizeof life);
      got = DB_comm_put(from, id, size, buf + at + 3 * sizeof(int), life + 2);
      if (got != size) {
        fprintf(stderr, "Error in frame/rtdb: from = %d, item = %d, received size = %d, local size = %d (%s)\n", from, id,
                size, got, DB_error());
        return 21;
      }
      if (id0 < 0) id0 = id;
      ++records;
      at += 3 * sizeof(int) + (size_t)size;
    }
  }
  {
    char item[BUFFER_SIZE];
    const int age = DB_get(from, id0, item);
    if (age < 2 || item[0] != 'a') return 22; /* the team-mate's value, at least the transit old */
  }
  printf("comm ok %d %d\n", frames, records);
  return 0;
}

int main(int argc, char **argv) {
  struct sockaddr_in a;
  int sock, rc;
  if (argc != 4) return 64;
  if (DB_init() == -1) return 1;
  sock = socket(AF_INET, SOCK_DGRAM, 0);
  memset(&a, 0, sizeof a);
  a.sin_family = AF_INET;
  a.sin_port = htons((unsigned short)atoi(argv[2]));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (strcmp(argv[1], "recv") == 0) {
    if (bind(sock, (struct sockaddr *)&a, sizeof a) != 0) return 2;
    printf("listening\n");
    fflush(stdout);
    rc = receive_frames(sock, atoi(argv[3]));
  } else {
    rc = send_frames(sock, &a, atoi(argv[3]));
  }
  close(sock);
  DB_free();
  return rc;
}
