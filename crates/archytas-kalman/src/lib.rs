//! The seed's scalar and 6-state Kalman filters on a general linear Kalman core, with an RTS smoother.

#![no_std]
