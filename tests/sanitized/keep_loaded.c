/* keep_loaded: an LD_PRELOAD library for the sanitized test run (scripts/test-sanitized).
 *
 * Some libraries load plug-ins with dlopen and unload them with dlclose before the process
 * exits: Open MPI its MCA components at MPI_Finalize, GLFW's glfwTerminate Mesa's GLX vendor
 * library and DRI driver. LeakSanitizer checks for leaks at exit, after the unloading, so what
 * those plug-ins still held is reported with "<unknown module>" frames that no suppression can
 * match, and what they kept reachable from their globals is reported as leaked.
 *
 * This dlclose leaves a library loaded when its path contains one of the colon-separated
 * substrings in SURFDIFF_KEEP_LOADED (e.g. "/mca_:/dri/") and passes every other call to the
 * C library's dlclose. Nothing else changes: the libraries' own exit-time code still runs.
 * Built without sanitizer flags (tests/CMakeLists.txt); only the sanitized run preloads it.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <link.h>
#include <stdlib.h>
#include <string.h>

static int kept(const char* path) {
  const char* list = getenv("SURFDIFF_KEEP_LOADED");
  if (!list || !path || !*path) return 0;
  for (const char* p = list; *p;) {
    const char* end = strchr(p, ':');
    const size_t n = end ? (size_t)(end - p) : strlen(p);
    if (n > 0) {
      for (const char* s = path; (s = strchr(s, p[0])) != NULL; ++s)
        if (strncmp(s, p, n) == 0) return 1;
    }
    if (!end) break;
    p = end + 1;
  }
  return 0;
}

int dlclose(void* handle) {
  static int (*next_dlclose)(void*);
  if (!next_dlclose) next_dlclose = (int (*)(void*))dlsym(RTLD_NEXT, "dlclose");
  struct link_map* map = NULL;
  if (handle && dlinfo(handle, RTLD_DI_LINKMAP, &map) == 0 && map && kept(map->l_name)) return 0;
  return next_dlclose(handle);
}
