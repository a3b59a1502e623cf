// cmocka from C++: the headers cmocka needs, in the order it needs them. Include it after
// every other header (its fail() macro clashes with std::basic_ios::fail).
#pragma once
// clang-format off
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <csetjmp>
extern "C" {
#include <cmocka.h>
}
// clang-format on
