// An LD_PRELOAD fault injector for the crash-at-any-point tests (issue 24). It counts the events
// by which a process changes files (write/writev/pwrite to a regular file, rename/renameat) and, at
// the NBV_FAULT_AT-th one (1-based), acts before the call happens:
//   NBV_FAULT_ACTION=kill    SIGKILL: no handler, no destructor, no flush runs (a crash or power cut
//                            of the process; the page cache keeps what was written before)
//   NBV_FAULT_ACTION=enospc  that call and every later one fails with ENOSPC (a full disk stays full)
//   NBV_FAULT_ACTION=eio     that call alone fails with EIO (a transient I/O error: later writes,
//                            such as the summary saying io_error, succeed)
// NBV_FAULT_PATH=text: only events on files whose path contains `text` count (the written file's
// path is read from /proc/self/fd; a rename counts by its target).
// NBV_FAULT_COUNT_FILE=path: at a normal exit the number of events is written there, so a test can
// sweep every k of a run. Without NBV_FAULT_AT nothing is injected (counting only).
// Only regular files count: what a run prints to a terminal or a pipe is no part of its directory.
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

extern "C" {

static long g_events = 0;
static long g_fault_at = -1;
static int g_action = 0;  // 0 kill, 1 enospc, 2 eio
static const char* g_path = nullptr;
static int g_ready = 0;

static void init(void) {
  if (g_ready) return;
  g_ready = 1;
  const char* at = getenv("NBV_FAULT_AT");
  if (at && *at) g_fault_at = strtol(at, nullptr, 10);
  const char* action = getenv("NBV_FAULT_ACTION");
  g_action = !action ? 0 : strcmp(action, "enospc") == 0 ? 1 : strcmp(action, "eio") == 0 ? 2 : 0;
  g_path = getenv("NBV_FAULT_PATH");
  if (g_path && !*g_path) g_path = nullptr;
}

// The errno the call must fail with (0: go on); does not return when the process is to be killed.
// `path` is the file the event changes (null: unknown, counts only without NBV_FAULT_PATH).
static int event(const char* path) {
  init();
  if (g_path && (!path || !strstr(path, g_path))) return 0;
  const long n = __atomic_add_fetch(&g_events, 1, __ATOMIC_SEQ_CST);
  if (g_fault_at < 1 || n < g_fault_at) return 0;
  if (g_action == 1) return ENOSPC;
  if (g_action == 2) return n == g_fault_at ? EIO : 0;
  if (n == g_fault_at) {
    syscall(SYS_kill, getpid(), SIGKILL);
    for (;;) pause();
  }
  return 0;
}

static int regularFile(int fd) {
  struct stat st;
  return fd > 2 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

// The event of a write to `fd`: its path, when a path filter asks for one.
static int fdEvent(int fd) {
  if (!g_ready) init();
  if (!g_path) return event(nullptr);
  char link[64], path[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const long n = syscall(SYS_readlinkat, AT_FDCWD, link, path, sizeof path - 1);
  if (n <= 0) return event(nullptr);
  path[n] = 0;
  return event(path);
}

#define REAL(ret, name, ...)                                           \
  static ret (*real_##name)(__VA_ARGS__) = nullptr;                       \
  if (!real_##name) real_##name = reinterpret_cast<ret (*)(__VA_ARGS__)>(dlsym(RTLD_NEXT, #name))

ssize_t write(int fd, const void* buf, size_t n) {
  REAL(ssize_t, write, int, const void*, size_t);
  if (regularFile(fd)) {
    if (const int e = fdEvent(fd)) {
      errno = e;
      return -1;
    }
  }
  return real_write(fd, buf, n);
}

ssize_t writev(int fd, const struct iovec* iov, int cnt) {
  REAL(ssize_t, writev, int, const struct iovec*, int);
  if (regularFile(fd)) {
    if (const int e = fdEvent(fd)) {
      errno = e;
      return -1;
    }
  }
  return real_writev(fd, iov, cnt);
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t off) {
  REAL(ssize_t, pwrite, int, const void*, size_t, off_t);
  if (regularFile(fd)) {
    if (const int e = fdEvent(fd)) {
      errno = e;
      return -1;
    }
  }
  return real_pwrite(fd, buf, n, off);
}

// NBV_FAULT_MUTATE_RENAME=copy turns rename into "truncate the target, copy, unlink": the
// non-atomic replacement the run's files must never use. It exists to check that the sweep can
// fail: with it a kill mid-copy leaves a half-written file, which the sweep must report.
static int copyRename(const char* from, const char* to) {
  const int in = static_cast<int>(syscall(SYS_openat, AT_FDCWD, from, O_RDONLY));
  if (in < 0) return -1;
  const int out = static_cast<int>(syscall(SYS_openat, AT_FDCWD, to, O_WRONLY | O_CREAT | O_TRUNC, 0644));
  if (out < 0) {
    syscall(SYS_close, in);
    return -1;
  }
  char buf[4096];
  for (;;) {
    const long n = syscall(SYS_read, in, buf, sizeof buf);
    if (n <= 0) break;
    if (write(out, buf, static_cast<size_t>(n)) != n) break;  // counted: a kill may land mid-copy
  }
  syscall(SYS_close, in);
  syscall(SYS_close, out);
  return static_cast<int>(syscall(SYS_unlinkat, AT_FDCWD, from, 0));
}

int rename(const char* from, const char* to) noexcept {
  REAL(int, rename, const char*, const char*);
  if (const int e = event(to)) {
    errno = e;
    return -1;
  }
  const char* mutate = getenv("NBV_FAULT_MUTATE_RENAME");
  if (mutate && strcmp(mutate, "copy") == 0) return copyRename(from, to);
  return real_rename(from, to);
}

int renameat(int dfd, const char* from, int tdfd, const char* to) noexcept {
  REAL(int, renameat, int, const char*, int, const char*);
  if (const int e = event(to)) {
    errno = e;
    return -1;
  }
  return real_renameat(dfd, from, tdfd, to);
}

__attribute__((destructor)) static void reportCount(void) {
  const char* path = getenv("NBV_FAULT_COUNT_FILE");
  if (!path || !*path) return;
  // Raw syscalls: this write must not count as an event of its own.
  const int fd = static_cast<int>(syscall(SYS_openat, AT_FDCWD, path, O_WRONLY | O_CREAT | O_TRUNC, 0644));
  if (fd < 0) return;
  char text[32];
  const int len = snprintf(text, sizeof text, "%ld\n", g_events);
  syscall(SYS_write, fd, text, static_cast<size_t>(len));
  syscall(SYS_close, fd);
}

}  // extern "C"
