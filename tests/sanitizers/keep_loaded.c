/* Linked into every executable of a sanitizer build (cmake/sanitizers.cmake): dlclose does
 * nothing, so no library is unmapped before LeakSanitizer runs at exit. Otherwise a leak in a
 * library that was unloaded (Mesa's DRI driver after eglTerminate, a plugin Boost.DLL closed)
 * has no module name or stack, and neither a suppression nor a reader can tell whose it is. */
int dlclose(void* handle) {
  (void)handle;
  return 0;
}
