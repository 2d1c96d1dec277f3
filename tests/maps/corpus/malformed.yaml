image: good.pgm
resolution: [0.05
origin: {
