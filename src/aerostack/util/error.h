// Error channels used across aerostack (see STYLE.md, rule 5).
//
//  * aerostack::Error: bad user input (options, files, formats). Its message is
//    one line that names the offending key, file or value; the CLI prints it as
//    "error: <message>" and exits non-zero.
//  * AEROSTACK_CHECK: caller bugs and broken internal invariants. Throws
//    aerostack::InternalError with file:line; never used for user input.
//  * Expected algorithmic failure (no homography, empty frame) is a value
//    (std::optional, a `success` flag), never an exception.
#pragma once

#include <stdexcept>
#include <string>

namespace aerostack {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void ThrowInternal(const char* file, int line, const char* expr,
                                const std::string& what);

}  // namespace aerostack

#define AEROSTACK_CHECK(cond)                                         \
  do {                                                                \
    if (!(cond)) ::aerostack::ThrowInternal(__FILE__, __LINE__, #cond, ""); \
  } while (0)

#define AEROSTACK_CHECK_MSG(cond, msg)                                   \
  do {                                                                   \
    if (!(cond)) ::aerostack::ThrowInternal(__FILE__, __LINE__, #cond, (msg)); \
  } while (0)
