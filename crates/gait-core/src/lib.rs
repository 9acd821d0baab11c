//! Hexapod gait engine (work in progress; see issue 2).
#![no_std]
