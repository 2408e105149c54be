# One phase of an optimal stride.
string kind        # 's1' (leg 1 alone), 's2' (leg 2 alone), 'd' (double stance) or 'f' (flight)
float64 start      # start time within the stride, sqrt(l/g)
float64 duration   # duration, sqrt(l/g)
