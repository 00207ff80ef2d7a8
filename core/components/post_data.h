#pragma once
// Data of the rigid posts: Model part and State part (filled by the post model).
#include <vector>

#include "model/types.h"

namespace nf {

struct Posts {
  int size() const { return 0; }
};

struct PostState {};

}  // namespace nf
