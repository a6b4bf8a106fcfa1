// A quadrilateral in image coordinates, corners ordered top-left, top-right, bottom-right,
// bottom-left (clockwise on screen, y pointing down).
#pragma once
#include <array>

#include <opencv2/core.hpp>

namespace baxter::vision {

using Quad = std::array<cv::Point2f, 4>;

// Reorders four points into top-left, top-right, bottom-right, bottom-left: sorted by angle around
// their centroid, then rotated so that the point with the smallest x + y comes first. Assumes the
// board is within 45 degrees of upright, which the camera's viewing pose guarantees.
Quad order_corners(const std::array<cv::Point2f, 4>& points);

// Shortest side / longest side (1 for a square seen head-on).
double side_ratio(const Quad& q);

// Area by the shoelace formula (positive for either orientation).
double quad_area(const Quad& q);

// True when all four corners are finite and the quadrilateral is strictly convex.
bool is_convex(const Quad& q);

}  // namespace baxter::vision
