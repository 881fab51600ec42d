//! Plane geometry: points, tolerance, transformations, intersections.
