mod qmaze;
