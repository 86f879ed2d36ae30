//! Shared input streams for the Archytas benchmarks.
