// A minimal check harness for the C++ tests (no test framework to install): CHECK(cond) and
// CHECK_EQ(a, b) count and report, finish() prints "N passed, M failed" (the line run scripts
// and CI read) and returns the exit status.
#ifndef GCFSEG_TESTS_CHECK_HPP
#define GCFSEG_TESTS_CHECK_HPP

#include <cstdio>
#include <sstream>
#include <string>

namespace check {
inline int &passed() { static int n = 0; return n; }
inline int &failed() { static int n = 0; return n; }

inline bool report(bool ok, const char *file, int line, const std::string &what) {
    if (ok) {
        ++passed();
    } else {
        ++failed();
        std::printf("FAIL %s:%d: %s\n", file, line, what.c_str());
        std::fflush(stdout);
    }
    return ok;
}

template <class A, class B>
bool report_eq(const A &a, const B &b, const char *file, int line, const char *expr_a,
               const char *expr_b) {
    const bool ok = (a == b);
    if (ok) return report(true, file, line, "");
    std::ostringstream s;
    s << expr_a << " == " << expr_b << "\n    left:  " << a << "\n    right: " << b;
    return report(false, file, line, s.str());
}

inline void section(const char *name) {
    std::printf("== %s\n", name);
    std::fflush(stdout);
}

inline int finish() {
    std::printf("%d passed, %d failed\n", passed(), failed());
    return failed() == 0 && passed() > 0 ? 0 : 1;
}
} // namespace check

// Variadic, so that a condition may hold commas (template arguments, braced lists).
#define CHECK(...) ::check::report(static_cast<bool>(__VA_ARGS__), __FILE__, __LINE__, #__VA_ARGS__)
#define CHECK_EQ(a, b) ::check::report_eq((a), (b), __FILE__, __LINE__, #a, #b)

#endif
