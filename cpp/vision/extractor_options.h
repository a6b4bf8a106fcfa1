// Tunable figures of the board extractor. Defaults are what the tests and the shipped model use.
#pragma once

namespace baxter::vision {

struct ExtractorOptions {
  int tile_size = 32;              // each cell becomes tile_size x tile_size (the MLP's input)
  int canonical_size = 256;        // side of the rectified board image the cells are cut from
  double cell_margin = 0.04;       // fraction of a cell's side cropped away on each side
  int detect_max_side = 640;       // the image is downscaled to this longer side to find edges
  double canny_low = 20.0;         // Canny hysteresis thresholds on the blurred image (per channel)
  double canny_high = 60.0;
  double low_contrast_factor = 3.0;  // a second detection pass divides both thresholds by this
  double min_area_fraction = 0.02; // the board covers at least this much of the image
  double max_area_fraction = 0.98;
  double min_side_ratio = 0.55;    // shortest / longest side of the quadrilateral (perspective)
  double border_margin_px = 2.0;   // a corner closer than this to the image edge: board cut off
  int max_candidates = 12;         // quadrilaterals verified per image, largest first
  double normalise_sigma = 6.0;    // Gaussian sigma (tile pixels) of the local-mean subtraction
  double normalise_floor = 6.0;    // grey levels: contrast floor, so a flat (empty) cell stays flat
  double normalise_clip = 4.0;     // normalised values are clipped to +-clip, then divided by it
  // extract_near: how far across each side of the expected outline the edges are looked for, and how
  // close to it the refined corners must lie (else the whole image is searched, as extract does). A
  // robot that knows where its camera is predicts the outline to a fraction of a pixel; a board that
  // moved by more (the phone nudged) is left to the full search, whose corners then show the move.
  double near_radius_px = 3.0;
  double near_agreement_px = 1.5;
};

}  // namespace baxter::vision
