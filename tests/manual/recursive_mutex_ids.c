/* Whether a process-shared recursive mutex keeps out a second process (docs/containers.md, the
 * start-up crash). "hold" makes the mutex in a shared-memory object, locks it for two seconds;
 * "try" tries to lock it meanwhile. glibc takes a recursive mutex for a thread whose id equals
 * the owner's, and thread ids are numbered per PID namespace: run both under `unshare -p -f`
 * (each is then pid 1) and the second process gets the mutex as well.
 *
 *   cc -o /tmp/rmx tests/manual/recursive_mutex_ids.c -lpthread
 *   /tmp/rmx hold & sleep 0.5; /tmp/rmx try; wait                        # busy
 *   unshare -p -f /tmp/rmx hold & sleep 0.5; unshare -p -f /tmp/rmx try; wait   # acquired
 */
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

static const char kName[] = "/coop_recursive_mutex_ids";

int main(int argc, char** argv) {
  if (argc != 2 || (strcmp(argv[1], "hold") != 0 && strcmp(argv[1], "try") != 0)) {
    fprintf(stderr, "usage: %s hold|try\n", argv[0]);
    return 2;
  }
  const int hold = strcmp(argv[1], "hold") == 0;
  const int fd = shm_open(kName, hold ? O_CREAT | O_RDWR | O_TRUNC : O_RDWR, 0600);
  if (fd < 0 || (hold && ftruncate(fd, sizeof(pthread_mutex_t)) != 0)) {
    perror(kName);
    return 2;
  }
  pthread_mutex_t* m = mmap(NULL, sizeof *m, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (m == MAP_FAILED) {
    perror("mmap");
    return 2;
  }
  if (hold) {
    pthread_mutexattr_t a;
    pthread_mutexattr_init(&a);
    pthread_mutexattr_setpshared(&a, PTHREAD_PROCESS_SHARED);
    pthread_mutexattr_settype(&a, PTHREAD_MUTEX_RECURSIVE);
    pthread_mutex_init(m, &a);
    pthread_mutex_lock(m);
    printf("hold: pid %d holds the mutex\n", (int)getpid());
    fflush(stdout);
    sleep(2);
    pthread_mutex_unlock(m);
    shm_unlink(kName);
    return 0;
  }
  const int rc = pthread_mutex_trylock(m);
  printf("try: pid %d, the mutex held by the other: %s\n", (int)getpid(),
         rc == 0 ? "acquired (two owners)" : "busy");
  return rc == 0 ? 1 : 0;
}
