#include "error.h"

#include <cstdio>

namespace swk {

// Thread-local so that two threads driving two worlds never read each other's message. A fixed array
// instead of std::string: reading it can never allocate, and the pointer stays valid until the next call.
static thread_local char g_message[1024];

void fail(swk_status status, const std::string& message) { throw Error{status, message}; }

void error_set(swk_status status, const char* message) {
  const char* prefix = swk_status_string(status);
  std::snprintf(g_message, sizeof(g_message), "%s: %s", prefix, message ? message : "");
}

void error_clear() { g_message[0] = '\0'; }

const char* error_message() { return g_message; }

}  // namespace swk
