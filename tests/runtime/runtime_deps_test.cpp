// lucent_runtime must never depend on CGAL, OpenMesh, GMP/MPFR or GL: a game or viewer embeds it.
// Three independent checks, each of which would catch a different way of breaking that rule:
//   1. the link closure CMake computed for each target (static and shared) (every library it would pull in,
//   transitively);
//   2. the undefined symbols of the built archive and shared library (nm), and the shared library's
//      NEEDED entries (readelf), which catch a header-only use that needs a
//      library at link time even when CMake was not told;
//   3. the shared objects mapped into this process, which links nothing but lucent_runtime and gtest.
// The matchers are tested on forbidden inputs first, so a check that can never fail is caught too.
#include <gtest/gtest.h>

// GCC 12 with -fsanitize=address reports a false -Wmaybe-uninitialized inside libstdc++'s <regex>
// (std::function in its NFA states); nothing in this file is affected.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <cstdio>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "lucent/runtime.hpp"

#ifndef LUCENT_RUNTIME_LINK_CLOSURE
#error "LUCENT_RUNTIME_LINK_CLOSURE must be defined by tests/runtime/CMakeLists.txt"
#endif
#ifndef LUCENT_RUNTIME_ARCHIVE
#error "LUCENT_RUNTIME_ARCHIVE must be defined by tests/runtime/CMakeLists.txt"
#endif
#if !defined(LUCENT_RUNTIME_SHARED_LIBRARY) || !defined(LUCENT_RUNTIME_SHARED_LINK_CLOSURE)
#error "LUCENT_RUNTIME_SHARED_LIBRARY and _LINK_CLOSURE must be defined by tests/runtime/CMakeLists.txt"
#endif

namespace {

// One line of `nm -C --undefined-only`, e.g. "                 U __gmpz_init".
bool forbidden_symbol(const std::string& nm_line) {
  static const std::regex kForbidden("__gmp|mpfr|CGAL::|OpenMesh::|^gl[A-Z]|OSMesa");
  static const std::regex kUndefined("^\\s*[Uw]\\s+(.*)$");
  std::smatch m;
  if (!std::regex_match(nm_line, m, kUndefined)) return false;
  return std::regex_search(m[1].str(), kForbidden);
}

bool is_undefined_symbol_line(const std::string& nm_line) {
  static const std::regex kUndefined("^\\s*[Uw]\\s+\\S.*$");
  return std::regex_match(nm_line, kUndefined);
}

// One link item: a target name, a library path, a -l flag or a generator expression.
bool forbidden_library(const std::string& item) {
  static const std::regex kForbidden(
      "cgal|openmesh|gmp|mpfr|osmesa|(^|[^a-z]|-l)(lib)?(gl|glx|gldispatch|glu|glew|glut|egl|opengl)([^a-z]|$"
      ")",
      std::regex::icase);
  return std::regex_search(item, kForbidden);
}

// One line of /proc/self/maps.
bool forbidden_mapping(const std::string& maps_line) {
  static const std::regex kForbidden("libgmp|libmpfr|libCGAL|libOpenMesh|libGL|libEGL|libOSMesa");
  return std::regex_search(maps_line, kForbidden);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

TEST(RuntimeDepsMatchers, CatchForbiddenSymbols) {
  EXPECT_TRUE(forbidden_symbol("                 U __gmpz_init"));
  EXPECT_TRUE(forbidden_symbol("                 U mpfr_add"));
  EXPECT_TRUE(forbidden_symbol(
      "                 U CGAL::assertion_fail(char const*, char const*, int, char const*)"));
  EXPECT_TRUE(forbidden_symbol("                 U OpenMesh::IO::read_mesh(...)"));
  EXPECT_TRUE(forbidden_symbol("                 U glDrawElements"));
  EXPECT_TRUE(forbidden_symbol("                 U OSMesaCreateContextAttribs"));
  EXPECT_TRUE(forbidden_symbol("                 w __gmpq_clear"));
  EXPECT_FALSE(forbidden_symbol("                 U memcpy"));
  EXPECT_FALSE(forbidden_symbol("                 U glm::detail::foo()"));
  EXPECT_FALSE(forbidden_symbol("                 U global_counter"));
  EXPECT_FALSE(forbidden_symbol("lbsp_io.cpp.o:"));
  EXPECT_TRUE(is_undefined_symbol_line("                 U memcpy"));
  EXPECT_FALSE(is_undefined_symbol_line("traversal.cpp.o:"));
}

TEST(RuntimeDepsMatchers, CatchForbiddenLibraries) {
  for (const char* bad :
       {"CGAL::CGAL", "$<LINK_ONLY:CGAL::CGAL>", "OpenMeshCore", "/usr/lib/x86_64-linux-gnu/libgmp.so",
        "gmpxx", "-lmpfr", "PkgConfig::OSMESA", "OpenGL::GL", "GL", "-lGL",
        "/usr/lib/x86_64-linux-gnu/libGL.so.1", "libGLX.so", "-lEGL"})
    EXPECT_TRUE(forbidden_library(bad)) << bad;
  for (const char* fine : {"glm::glm", "TBB::tbb", "Threads::Threads", "/usr/lib/libglib-2.0.so", "m", "dl"})
    EXPECT_FALSE(forbidden_library(fine)) << fine;
}

TEST(RuntimeDepsMatchers, CatchForbiddenMappings) {
  EXPECT_TRUE(forbidden_mapping(
      "7f1c2a000000-7f1c2a020000 r--p 00000000 08:01 123 /usr/lib/x86_64-linux-gnu/libgmp.so.10.5.0"));
  EXPECT_TRUE(forbidden_mapping(
      "7f1c2a000000-7f1c2a020000 r-xp 00000000 08:01 123 /usr/lib/x86_64-linux-gnu/libGLX.so.0"));
  EXPECT_TRUE(forbidden_mapping(
      "7f1c2a000000-7f1c2a020000 r-xp 00000000 08:01 123 /usr/lib/x86_64-linux-gnu/libOSMesa.so.8"));
  EXPECT_FALSE(forbidden_mapping(
      "7f1c2a000000-7f1c2a020000 r-xp 00000000 08:01 123 /usr/lib/x86_64-linux-gnu/libstdc++.so.6"));
}

TEST(RuntimeDeps, LinkClosureHasNoForbiddenLibrary) {
  // Items are separated by '|'; generator expressions come with $<...> rewritten as $[...].
  for (const std::string& item : split(LUCENT_RUNTIME_LINK_CLOSURE, '|'))
    EXPECT_FALSE(forbidden_library(item)) << "lucent_runtime links " << item;
  for (const std::string& item : split(LUCENT_RUNTIME_SHARED_LINK_CLOSURE, '|'))
    EXPECT_FALSE(forbidden_library(item)) << "lucent_runtime_shared links " << item;
}

// The output lines of `command`, which must exit with status 0.
std::vector<std::string> command_lines(const std::string& command) {
  std::vector<std::string> lines;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  EXPECT_NE(pipe, nullptr) << command;
  if (!pipe) return lines;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe.get())) {
    std::string line = buf;
    if (!line.empty() && line.back() == '\n') line.pop_back();
    lines.push_back(line);
  }
  const int status = ::pclose(pipe.release());
  EXPECT_EQ(status, 0) << command;
  return lines;
}

void expect_no_forbidden_symbols(const std::string& nm_command, const std::string& file) {
  const std::string command = nm_command + " '" + file + "' 2>&1";
  std::size_t undefined = 0;
  for (const std::string& line : command_lines(command)) {
    if (is_undefined_symbol_line(line)) ++undefined;
    EXPECT_FALSE(forbidden_symbol(line)) << file << ": " << line;
  }
  // The library certainly calls memcpy or operator new: zero lines would mean nm read nothing.
  EXPECT_GT(undefined, 0u) << command;
}

TEST(RuntimeDeps, ArchiveHasNoForbiddenSymbols) {
  expect_no_forbidden_symbols("nm -C --undefined-only", LUCENT_RUNTIME_ARCHIVE);
}

TEST(RuntimeDeps, SharedLibraryHasNoForbiddenSymbolsOrLibraries) {
  expect_no_forbidden_symbols("nm -D -C --undefined-only", LUCENT_RUNTIME_SHARED_LIBRARY);
  // The libraries it needs at load time (its DT_NEEDED entries).
  std::size_t needed = 0;
  for (const std::string& line :
       command_lines(std::string("readelf -d '") + LUCENT_RUNTIME_SHARED_LIBRARY + "'"))
    if (line.find("(NEEDED)") != std::string::npos) {
      ++needed;
      EXPECT_FALSE(forbidden_library(line.substr(line.find('['))))
          << LUCENT_RUNTIME_SHARED_LIBRARY << " needs " << line;
    }
  EXPECT_GT(needed, 0u) << "readelf found no NEEDED entry (libc at least)";
}

TEST(RuntimeDeps, ProcessMapsHaveNoForbiddenLibrary) {
  // Use the library so that a static link keeps it (and anything it drags in).
  const std::vector<uint8_t> bytes = lucent::encode_lbsp(lucent::BspModel{});
  EXPECT_NO_THROW(lucent::decode_lbsp(bytes.data(), bytes.size(), "empty"));

  std::ifstream maps("/proc/self/maps");
  ASSERT_TRUE(maps) << "cannot read /proc/self/maps";
  std::string line;
  std::size_t lines = 0;
  while (std::getline(maps, line)) {
    ++lines;
    EXPECT_FALSE(forbidden_mapping(line)) << line;
  }
  EXPECT_GT(lines, 0u);
}

}  // namespace
