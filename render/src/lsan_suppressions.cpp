// LeakSanitizer reports about 480 bytes that libOSMesa never frees (design.md, Stack notes); suppress
// exactly that library. Only sanitizer builds call this hook.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
