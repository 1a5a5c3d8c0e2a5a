// LeakSanitizer reports about 480 bytes that libOSMesa never frees (docs/architecture.md, "OSMesa");
// suppress exactly that library. Compiled into each program that links lucent_render, in sanitizer
// builds only (render/CMakeLists.txt).
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\n";
}
