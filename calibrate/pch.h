// The headers nearly every C++ translation unit of zoomcal parses (Eigen, OpenCV, the standard
// library), compiled once per build into a precompiled header (the Makefile's PCH rule) and
// included before each source with -include. Parsing them took about 3 s of every compile, the
// larger part of most. Nothing here may depend on a macro a source defines first: sources that
// need Eigen include it through adjust/eigen.h (EIGEN_NO_DEBUG), as this header does.

#include "adjust/eigen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
