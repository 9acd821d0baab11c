mod qmaze;
mod sim;
