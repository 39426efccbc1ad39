// Sanitizer runtime options compiled into every program of the sanitizer build (efgsim, the
// tests, the fuzzer), so that they hold however a program is started, also as a child of a
// test. abort_on_error: a report ends the process with SIGABRT, which no expected exit status
// (efgsim's 1 output error, 2 bad input) can be mistaken for; ASan's default exit status 1
// could.
extern "C" const char* __asan_default_options() {
  return "abort_on_error=1:detect_leaks=1:strict_string_checks=1:"
         "detect_stack_use_after_return=1:check_initialization_order=1";
}

extern "C" const char* __ubsan_default_options() {
  return "print_stacktrace=1:halt_on_error=1:abort_on_error=1";
}

// Leaks inside third-party libraries only; each entry is explained in the file.
// use_tls=0: LeakSanitizer (clang 14) does not scan thread-local storage as roots. Its walk of
// the dynamic TLS blocks crashed its own tracer (SIGSEGV at 0x1818, "LeakSanitizer has
// encountered a fatal error") at the exit of `efgsim render` for some lengths of the command
// line (reproducible: -o /tmp/efgsim-paths-follow-26002/png, not -o /tmp/q/png), since the
// binary links the view's libraries. Not scanning TLS can only report more, never hide a leak;
// the one it reports, inside the dynamic loader, is suppressed in lsan.supp.
extern "C" const char* __lsan_default_options() {
  return "suppressions=" EFGSIM_LSAN_SUPPRESSIONS ":print_suppressions=0:use_tls=0";
}

// Shared objects stay loaded until the process ends. Mesa's EGL loads its driver (and glvnd its
// vendor library) with dlopen and unloads it in eglTerminate/at exit; LeakSanitizer runs after
// that, so the driver's own allocations would be reported from "<unknown module>", which no
// suppression by library name can match. Kept loaded, they carry their library's name and
// lsan.supp names them. Only in the sanitizer build (this file is linked nowhere else).
extern "C" int dlclose(void*) {
  return 0;
}
