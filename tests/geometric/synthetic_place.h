// A synthetic textured place for the geometric tests and benchmark: a random
// canvas of shapes and text-like strokes (fixed seed), seen by "cells" that
// look at overlapping vertical bands and "headings" that look at overlapping
// horizontal bands, like a camera turning in 45-degree steps. Not a camera
// model (no parallax); it exercises matching, clustering and search.
#pragma once

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace camploc::geotest {

struct SyntheticPlace {
    int cells = 20;
    int headings = 8;
    int widthPx = 320;
    int heightPx = 120;
    cv::Mat canvas;

    SyntheticPlace(int cellCount, int headingCount, int width, int height, unsigned seed = 7)
        : cells(cellCount), headings(headingCount), widthPx(width), heightPx(height) {
        const int cw = headingStepPx() * headings + widthPx + 64;
        const int ch = cellStepPx() * cells + heightPx + 64;
        canvas = cv::Mat(ch, cw, CV_8UC1, cv::Scalar(128));
        cv::RNG rng(seed);
        const int shapes = cw * ch / 180;
        for (int i = 0; i < shapes; ++i) {
            const cv::Point c(rng.uniform(0, cw), rng.uniform(0, ch));
            const cv::Scalar colour(rng.uniform(0, 256));
            switch (rng.uniform(0, 3)) {
                case 0:
                    cv::circle(canvas, c, rng.uniform(2, 14), colour, cv::FILLED, cv::LINE_AA);
                    break;
                case 1:
                    cv::rectangle(canvas, c, c + cv::Point(rng.uniform(3, 24), rng.uniform(3, 24)),
                                  colour, cv::FILLED);
                    break;
                default:
                    cv::line(canvas, c, c + cv::Point(rng.uniform(-20, 20), rng.uniform(-20, 20)),
                             colour, rng.uniform(1, 4), cv::LINE_AA);
            }
        }
        cv::GaussianBlur(canvas, canvas, cv::Size(0, 0), 0.8);
    }

    int headingStepPx() const { return widthPx * 3 / 4; }
    int cellStepPx() const { return heightPx / 2; }

    /// The view from `cell` at `heading`, shifted by (dxPx, dyPx), rotated by
    /// rotDeg, with Gaussian noise of standard deviation noiseSigma (grey levels).
    cv::Mat view(int cell, int heading, double dxPx, double dyPx, double rotDeg, double noiseSigma,
                 unsigned noiseSeed) const {
        const double x0 = 32 + heading * headingStepPx() + dxPx;
        const double y0 = 32 + cell * cellStepPx() + dyPx;
        const cv::Point2f centre(static_cast<float>(x0 + widthPx / 2.0),
                                 static_cast<float>(y0 + heightPx / 2.0));
        cv::Mat m = cv::getRotationMatrix2D(centre, rotDeg, 1.0);
        m.at<double>(0, 2) -= x0;
        m.at<double>(1, 2) -= y0;
        cv::Mat out;
        cv::warpAffine(canvas, out, m, cv::Size(widthPx, heightPx), cv::INTER_LINEAR,
                       cv::BORDER_REFLECT);
        if (noiseSigma > 0) {
            cv::Mat noise(out.size(), CV_32F);
            cv::RNG rng(noiseSeed);
            rng.fill(noise, cv::RNG::NORMAL, 0.0, noiseSigma);
            cv::Mat f;
            out.convertTo(f, CV_32F);
            f += noise;
            f.convertTo(out, CV_8U);
        }
        return out;
    }
};

}  // namespace camploc::geotest
