// Linked into the tests that run under umockdev (libumockdev-preload linked in). In the ASan
// build LeakSanitizer's exit-time leak scan crashes (SIGSEGV after every test passed) in those
// processes (seen with umockdev 0.17 and clang 14; most likely the preload library's wrappers of
// libc file and ioctl calls, which the scan runs into). This
// turns the leak check (only it; ASan and UBSan stay on) off for these binaries, through the
// documented LSan hook. Leaks in the code they test are still found by the other tests of the
// same code (drivers_test, the serve scripts), which run with the leak check.
extern "C" int __lsan_is_turned_off() { return 1; }
