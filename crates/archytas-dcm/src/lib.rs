//! The seed's DCM attitude filter with PI drift correction (Premerlani & Bizard), faithful and improved.

#![no_std]
