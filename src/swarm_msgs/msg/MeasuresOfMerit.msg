# The five measures of merit of a path (thesis 3.1.1, eq. 3.3 - 3.5).
float64 path                        # Euclidean length, metres (eq. 3.3)
float64 climb                       # sum of positive altitude changes, metres (eq. 3.4)
float64 detect                      # weighted count of crossed cells seen by a threat's radar (eq. 3.5)
float64 kill                        # lethality-weighted count of crossed cells inside kill rings
float64 terrain                     # summed hideability (observer count) of crossed cells
