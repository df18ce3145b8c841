# `pd` controller plugin: the baseline compared against `ibvs`.
cropnav_add_plugin(cropnav_controller_pd controller pd src/pd_controller.cpp)
