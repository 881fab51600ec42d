//! Pictures: shapes, labels, derivation strips as SVG (exact arcs) and PNG (tiny-skia).
