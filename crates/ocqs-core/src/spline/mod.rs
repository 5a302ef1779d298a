//! Splines of the paper's appendices: the clamped cubic spline (Appendix A), the quadratic
//! relation (Appendix B) and the equal-interval Hermite system (Appendix C).
