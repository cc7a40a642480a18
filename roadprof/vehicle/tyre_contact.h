#pragma once
// Tyre contact over short road features: the basic enveloping
// model.
//
// A point contact follows every 5 cm bump in full; a real tyre's contact
// patch (some 0.1-0.25 m long on a car or jeep) bridges and swallows
// features shorter than itself. The simplest model of that, and the one the
// International Roughness Index prescribes for the same purpose, replaces
// the road under the tyre by its moving average over the contact length L:
//   z_e(x) = (1 / L) * integral_{x - L/2}^{x + L/2} z(s) ds,
// a filter with the response sinc(n L) in spatial frequency n (zero at
// wavelengths L, L/2, ...; -1 dB at n = 0.26 / L, so for L = 0.2 m the
// ISO 8608 band below 1.3 cycle/m passes within 1 dB).
// Here z is the road linear between its samples, the integral is exact for
// it, and z_e is evaluated at the road's own sample positions (linear
// between them, as every road). The effective road is shorter by L/2 at each
// end: the windows stay on the road, nothing is padded.
//
// References: M. W. Sayers, "On the calculation of International Roughness
// Index from longitudinal road profile", Transportation Research Record 1501
// (1995) 1-12 (the 250 mm moving average "simulates the tyre's enveloping");
// A. J. C. Schmeitz, "A semi-empirical three-dimensional model of the
// pneumatic tyre rolling over arbitrarily uneven road surfaces", PhD thesis,
// TU Delft (2004), ch. 3 (the basic enveloping functions and the tandem-cam
// model, a closer fit than the moving average for steps and cleats; not
// implemented here).
#include "roadprof/road/profile.h"

namespace roadprof::vehicle {

// The moving average of both tracks over `length_m` (> 0), at the samples of
// `road` whose windows lie on it. Throws InputError (field
// "tyre.contact_length_m") when the road is not longer than the window.
road::RoadProfile ContactFiltered(const road::RoadProfile& road, double length_m);

}  // namespace roadprof::vehicle
