// Errors inside the library are C++ exceptions of one type; api.cpp catches every exception at the
// boundary (swk_guard) and turns it into a status plus the thread-local message.
#pragma once
#include <string>
#include "swimkit/swimkit.h"

namespace swk {

struct Error {
  swk_status status;
  std::string message;
};

[[noreturn]] void fail(swk_status status, const std::string& message);
void error_set(swk_status status, const char* message);
void error_clear();
const char* error_message();

// Runs f, converting anything it throws into a status. Nothing escapes.
template <class F>
swk_status guard(F&& f) noexcept {
  try {
    error_clear();
    f();
    return SWK_OK;
  } catch (const Error& e) {
    error_set(e.status, e.message.c_str());
    return e.status;
  } catch (const std::bad_alloc&) {
    error_set(SWK_INTERNAL, "out of memory");
    return SWK_INTERNAL;
  } catch (const std::exception& e) {
    error_set(SWK_INTERNAL, e.what());
    return SWK_INTERNAL;
  } catch (...) {
    error_set(SWK_INTERNAL, "unknown internal error");
    return SWK_INTERNAL;
  }
}

}  // namespace swk
