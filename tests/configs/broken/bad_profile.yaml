profile: tinny
